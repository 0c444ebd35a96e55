! Real kind shared by every engine module and by generated problem modules.
module coathanger_kinds
  use iso_c_binding, only: c_double, c_int, c_intptr_t
  implicit none
  private
  integer, parameter, public :: dp = c_double
end module coathanger_kinds
