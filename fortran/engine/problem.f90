! The problem interface: a BVP u' = f(u,p), b(u(0),u(1),p) = 0, int q(u,p) ds = 0,
! reached through the addresses of generated bind(c) routines.
module problem_interface
  use iso_c_binding, only: c_int, c_double, c_intptr_t, c_funptr, c_f_procpointer
  use coathanger_kinds, only: dp
  implicit none
  private

  abstract interface
     subroutine func_routine(ndim, u, npar, par, ijac, f, dfdu, dfdp) bind(c)
       import :: c_int, c_double
       integer(c_int), value :: ndim, npar, ijac
       real(c_double), intent(in) :: u(ndim), par(npar)
       real(c_double), intent(inout) :: f(ndim), dfdu(ndim, ndim), dfdp(ndim, npar)
     end subroutine func_routine
     subroutine bcnd_routine(ndim, u0, u1, npar, par, nbc, ijac, fb, dbdu0, dbdu1, dbdp) bind(c)
       import :: c_int, c_double
       integer(c_int), value :: ndim, npar, nbc, ijac
       real(c_double), intent(in) :: u0(ndim), u1(ndim), par(npar)
       real(c_double), intent(inout) :: fb(nbc), dbdu0(nbc, ndim), dbdu1(nbc, ndim), dbdp(nbc, npar)
     end subroutine bcnd_routine
     subroutine icnd_routine(ndim, u, npar, par, nint, ijac, fi, didu, didp) bind(c)
       import :: c_int, c_double
       integer(c_int), value :: ndim, npar, nint, ijac
       real(c_double), intent(in) :: u(ndim), par(npar)
       real(c_double), intent(inout) :: fi(nint), didu(nint, ndim), didp(nint, npar)
     end subroutine icnd_routine
     ! With data (values given per collocation point, not solved for).
     subroutine dfunc_routine(ndim, u, ndata, d, npar, par, ijac, f, dfdu, dfdp) bind(c)
       import :: c_int, c_double
       integer(c_int), value :: ndim, ndata, npar, ijac
       real(c_double), intent(in) :: u(ndim), d(ndata), par(npar)
       real(c_double), intent(inout) :: f(ndim), dfdu(ndim, ndim), dfdp(ndim, npar)
     end subroutine dfunc_routine
     subroutine dbcnd_routine(ndim, u0, u1, ndata, d0, d1, npar, par, nbc, ijac, fb, dbdu0, dbdu1, dbdp) bind(c)
       import :: c_int, c_double
       integer(c_int), value :: ndim, ndata, npar, nbc, ijac
       real(c_double), intent(in) :: u0(ndim), u1(ndim), d0(ndata), d1(ndata), par(npar)
       real(c_double), intent(inout) :: fb(nbc), dbdu0(nbc, ndim), dbdu1(nbc, ndim), dbdp(nbc, npar)
     end subroutine dbcnd_routine
  end interface

  type, public :: problem_t
     integer :: ndim = 0, nbc = 0, nint = 0, npar = 0
     ! AUTO's IPS=1: equilibria F(u,p) = 0 of func, solved exactly as the BVP
     ! u' = 0 on [0,1] with the NBC = NDIM conditions F(u(0),p) = 0.
     logical :: algebraic = .false.
     ! AUTO's IPS=2: periodic orbits of u' = f(u,p) (periodic.f90), the BVP
     ! u' = T f(u,p), u(0) = u(1) with T = PAR(period_index), NBC = NDIM,
     ! NINT = 1 (the phase condition); npar_model: the parameters func takes
     ! (npar, the engine's, includes the period slot).
     logical :: periodic = .false.
     integer :: npar_model = 0
     ! A periodic problem with conditions of its own (the extended systems of
     ! folds, period doublings and tori of cycles): the orbit is the first
     ! nphase components (periodic, phase condition); the problem's own
     ! nbc_model boundary and nint_model integral conditions follow.
     integer :: nphase = 0, nbc_model = 0, nint_model = 0
     ! Its integral conditions see the reference too (the last accepted
     ! solution, all ndim components, as the phase condition's): icnd is
     ! called with 2 ndim states, u then the reference at the same node.
     logical :: ic_reference = .false.
     procedure(func_routine), pointer, nopass :: func => null()
     procedure(bcnd_routine), pointer, nopass :: bcnd => null()
     procedure(icnd_routine), pointer, nopass :: icnd => null()
     ! ndata > 0: f and the boundary conditions take data (time_stepping.f90),
     ! through dfunc and dbcnd instead of func and bcnd.
     integer :: ndata = 0
     procedure(dfunc_routine), pointer, nopass :: dfunc => null()
     procedure(dbcnd_routine), pointer, nopass :: dbcnd => null()
  end type problem_t

  ! AUTO's PAR(11): the period of a periodic orbit.
  integer, parameter, public :: period_index = 11

  public :: problem_from_addresses, problem_with_data, eval_func, eval_bcnd

contains

  subroutine problem_from_addresses(prob, func_addr, bcnd_addr, icnd_addr, ndim, nbc, nint, npar)
    type(problem_t), intent(out) :: prob
    integer(c_intptr_t), intent(in) :: func_addr, bcnd_addr, icnd_addr
    integer, intent(in) :: ndim, nbc, nint, npar
    type(c_funptr) :: fp
    prob%ndim = ndim
    prob%nbc = nbc
    prob%nint = nint
    prob%npar = npar
    prob%npar_model = npar
    fp = transfer(func_addr, fp)
    call c_f_procpointer(fp, prob%func)
    fp = transfer(bcnd_addr, fp)
    call c_f_procpointer(fp, prob%bcnd)
    fp = transfer(icnd_addr, fp)
    call c_f_procpointer(fp, prob%icnd)
  end subroutine problem_from_addresses

  ! A problem with data (NINT = 0) from the addresses of its dfunc and dbcnd.
  subroutine problem_with_data(prob, func_addr, bcnd_addr, ndim, ndata, nbc, npar)
    type(problem_t), intent(out) :: prob
    integer(c_intptr_t), intent(in) :: func_addr, bcnd_addr
    integer, intent(in) :: ndim, ndata, nbc, npar
    type(c_funptr) :: fp
    prob%ndim = ndim
    prob%ndata = ndata
    prob%nbc = nbc
    prob%npar = npar
    prob%npar_model = npar
    fp = transfer(func_addr, fp)
    call c_f_procpointer(fp, prob%dfunc)
    fp = transfer(bcnd_addr, fp)
    call c_f_procpointer(fp, prob%dbcnd)
  end subroutine problem_with_data

  ! The right-hand side the collocation sees (zero for an algebraic problem,
  ! T f for a periodic one, with d/dT = f).
  subroutine eval_func(prob, u, par, ijac, f, dfdu, dfdp, d)
    type(problem_t), intent(in) :: prob
    real(dp), intent(in) :: u(:), par(:)
    integer, intent(in) :: ijac
    real(dp), intent(inout) :: f(:), dfdu(:,:), dfdp(:,:)
    real(dp), intent(in), optional :: d(:)
    integer :: m
    real(dp) :: period
    if (prob%ndata > 0) then
       call prob%dfunc(prob%ndim, u, prob%ndata, d, prob%npar, par, ijac, f, dfdu, dfdp)
    else if (prob%algebraic) then
       f = 0.0_dp
       dfdu = 0.0_dp
       dfdp = 0.0_dp
    else if (prob%periodic) then
       m = prob%npar_model
       period = par(period_index)
       call prob%func(prob%ndim, u, m, par(1:m), ijac, f, dfdu, dfdp(:, 1:m))
       if (ijac /= 0) then
          dfdu = period * dfdu
          dfdp(:, 1:m) = period * dfdp(:, 1:m)
          dfdp(:, m + 1:) = 0.0_dp
          dfdp(:, period_index) = f
       end if
       f = period * f
    else
       call prob%func(prob%ndim, u, prob%npar, par, ijac, f, dfdu, dfdp)
    end if
  end subroutine eval_func

  ! The boundary conditions (F(u(0),p) for an algebraic problem, u(0) - u(1)
  ! for a periodic one).
  subroutine eval_bcnd(prob, u0, u1, par, ijac, fb, dbdu0, dbdu1, dbdp, d0, d1)
    type(problem_t), intent(in) :: prob
    real(dp), intent(in) :: u0(:), u1(:), par(:)
    integer, intent(in) :: ijac
    real(dp), intent(inout) :: fb(:), dbdu0(:,:), dbdu1(:,:), dbdp(:,:)
    real(dp), intent(in), optional :: d0(:), d1(:)
    integer :: i, n, k, m
    if (prob%ndata > 0) then
       call prob%dbcnd(prob%ndim, u0, u1, prob%ndata, d0, d1, prob%npar, par, prob%nbc, ijac, &
            fb, dbdu0, dbdu1, dbdp)
    else if (prob%periodic) then
       n = prob%nphase
       fb(1:n) = u0(1:n) - u1(1:n)
       dbdu0 = 0.0_dp
       dbdu1 = 0.0_dp
       dbdp = 0.0_dp
       do i = 1, n
          dbdu0(i, i) = 1.0_dp
          dbdu1(i, i) = -1.0_dp
       end do
       if (prob%nbc_model > 0) then
          k = prob%nbc_model
          m = prob%npar_model
          call prob%bcnd(prob%ndim, u0, u1, m, par(1:m), k, ijac, fb(n + 1:n + k), &
               dbdu0(n + 1:n + k, :), dbdu1(n + 1:n + k, :), dbdp(n + 1:n + k, 1:m))
       end if
    else if (prob%algebraic) then
       call prob%func(prob%ndim, u0, prob%npar, par, ijac, fb, dbdu0, dbdp)
       dbdu1 = 0.0_dp
    else
       call prob%bcnd(prob%ndim, u0, u1, prob%npar, par, prob%nbc, ijac, fb, dbdu0, dbdu1, dbdp)
    end if
  end subroutine eval_bcnd

end module problem_interface
