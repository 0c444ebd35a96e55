! Events of a run: the special points a continuation looks for, as a table
! built once from the settings. Each entry says which test function changes
! sign at the event, how it is located and what type the located point gets;
! the continuation only walks the table. New kinds of event (HB, HH, ...)
! are a new test function here and their rows in event_table.
module events
  use coathanger_kinds, only: dp
  use settings, only: settings_t
  use branch_record, only: ty_lp, ty_bp, ty_uz, ty_ep
  implicit none
  private

  ! Test functions.
  integer, parameter, public :: test_fold = 1, & ! dPAR(ICP(1))/ds
       test_det = 2, &                           ! sign of det of the bordered Jacobian
       test_par = 3, &                           ! sense * (PAR(ipar) - value)
       test_norm = 4                             ! sense * (L2 norm - value)
  ! Location methods.
  integer, parameter, public :: locate_falsi = 1, & ! Illinois regula falsi in arclength
       locate_pinned = 2                            ! one Newton solve, ICP(kfree) = value

  type, public :: event_t
     character(len=8) :: name = ''     ! in messages: LP, BP, UZ, RL0, RL1, A0, A1
     integer :: ty = 0                 ! type of the located point
     integer :: test = 0
     integer :: method = locate_falsi
     integer :: ipar = 0               ! test_par: the parameter's index
     integer :: kfree = 0              ! locate_pinned: its position in ICP
     real(dp) :: value = 0.0_dp
     real(dp) :: sense = 1.0_dp
     real(dp) :: rtol = 0.0_dp         ! location tolerance, relative to the step
     integer :: stop_after = 0         ! the run ends at its stop_after-th location (0: never)
  end type event_t

  ! A test function value kept as sign and log magnitude (determinants overflow).
  type, public :: test_value
     real(dp) :: sgn = 0.0_dp, logabs = 0.0_dp
  end type test_value

  ! What the test functions read at a point besides its parameters: the
  ! tangent's PAR(ICP(1)) component, the determinant of the factorisation
  ! there (sign, log|det|; log|det| = -huge for an exactly singular one)
  ! and the L2 norm of u.
  type, public :: test_point_t
     real(dp) :: pdot1 = 0.0_dp, det_sign = 0.0_dp, log_det = 0.0_dp, l2norm = 0.0_dp
  end type test_point_t

  public :: event_table, evaluate_tests, first_event, ratio
  public :: uses_factorisation, mesh_dependent, singular_at_zero

contains

  ! The events of a run, in the order ties are broken: LP, BP, the UZR
  ! values, RL0, RL1, A0, A1.
  subroutine event_table(st, table)
    type(settings_t), intent(in) :: st
    type(event_t), allocatable, intent(out) :: table(:)
    type(event_t) :: rows(6 + size(st%uzr_index))
    integer :: n, j, m
    n = 0
    if (st%ilp > 0) call add(event_t('LP', ty_lp, test_fold, locate_falsi, 0, 0, 0.0_dp, 1.0_dp, &
         st%epss, st%stop_lp))
    ! As AUTO-07p: BVP branch points for |ISP| >= 2 except ISP = 4.
    if (abs(st%isp) >= 2 .and. abs(st%isp) /= 4) call add(event_t('BP', ty_bp, test_det, &
         locate_falsi, 0, 0, 0.0_dp, 1.0_dp, st%epss, st%stop_bp))
    do j = 1, size(st%uzr_index)
       ! A value of a free parameter is located directly (pinned).
       m = findloc(st%icp, st%uzr_index(j), dim=1, back=.true.)
       call add(event_t('UZ', ty_uz, test_par, merge(locate_pinned, locate_falsi, m > 0), &
            st%uzr_index(j), m, st%uzr_value(j), 1.0_dp, 1.0e-12_dp, merge(1, 0, st%uzr_stop(j) /= 0)))
    end do
    if (st%rl0 > -huge(1.0_dp)) call add(event_t('RL0', ty_ep, test_par, locate_pinned, &
         st%icp(1), 1, st%rl0, 1.0_dp, 1.0e-12_dp, 1))
    if (st%rl1 < huge(1.0_dp)) call add(event_t('RL1', ty_ep, test_par, locate_pinned, &
         st%icp(1), 1, st%rl1, -1.0_dp, 1.0e-12_dp, 1))
    if (st%a0 > -huge(1.0_dp)) call add(event_t('A0', ty_ep, test_norm, locate_falsi, &
         0, 0, st%a0, 1.0_dp, 1.0e-12_dp, 1))
    if (st%a1 < huge(1.0_dp)) call add(event_t('A1', ty_ep, test_norm, locate_falsi, &
         0, 0, st%a1, -1.0_dp, 1.0e-12_dp, 1))
    table = rows(1:n)
  contains
    subroutine add(e)
      type(event_t), intent(in) :: e
      n = n + 1
      rows(n) = e
    end subroutine add
  end subroutine event_table

  ! Tests read from the factorisation and tangent at a point (LP, BP): a
  ! crossing seen on a chord step is confirmed with refactored ends.
  elemental logical function uses_factorisation(e)
    type(event_t), intent(in) :: e
    uses_factorisation = e%test == test_fold .or. e%test == test_det
  end function uses_factorisation

  ! Tests whose values on different meshes do not compare (determinants).
  elemental logical function mesh_dependent(e)
    type(event_t), intent(in) :: e
    mesh_dependent = e%test == test_det
  end function mesh_dependent

  ! The bordered system is singular at the event (a BP): Newton is full
  ! there, and the located point keeps the tangent of the point before.
  elemental logical function singular_at_zero(e)
    type(event_t), intent(in) :: e
    singular_at_zero = e%test == test_det
  end function singular_at_zero

  pure subroutine evaluate_tests(table, par, at, tau)
    type(event_t), intent(in) :: table(:)
    real(dp), intent(in) :: par(:)
    type(test_point_t), intent(in) :: at
    type(test_value), intent(out) :: tau(:)
    integer :: e
    do e = 1, size(table)
       select case (table(e)%test)
       case (test_fold)
          tau(e) = plain(at%pdot1)
       case (test_det)
          tau(e)%sgn = at%det_sign
          tau(e)%logabs = at%log_det
          if (at%log_det <= -huge(1.0_dp)) tau(e)%sgn = 0.0_dp
       case (test_par)
          tau(e) = plain(table(e)%sense * (par(table(e)%ipar) - table(e)%value))
       case (test_norm)
          tau(e) = plain(table(e)%sense * (at%l2norm - table(e)%value))
       end select
    end do
  end subroutine evaluate_tests

  pure function plain(v) result(t)
    real(dp), intent(in) :: v
    type(test_value) :: t
    t%sgn = sign(1.0_dp, v)
    if (v == 0.0_dp) then
       t%sgn = 0.0_dp
       t%logabs = -huge(1.0_dp)
    else
       t%logabs = log(abs(v))
    end if
  end function plain

  ! a / b for two test values.
  pure real(dp) function ratio(a, b)
    type(test_value), intent(in) :: a, b
    if (b%sgn == 0.0_dp) then
       ratio = -huge(1.0_dp)
    else if (a%sgn == 0.0_dp) then
       ratio = 0.0_dp
    else
       ratio = a%sgn * b%sgn * exp(min(700.0_dp, a%logabs - b%logabs))
    end if
  end function ratio

  ! The event whose test changes sign first (by linear interpolation), or 0.
  pure integer function first_event(tau, taunew)
    type(test_value), intent(in) :: tau(:), taunew(:)
    integer :: e
    real(dp) :: fraction, best
    first_event = 0
    best = 2.0_dp
    do e = 1, size(tau)
       if (tau(e)%sgn * taunew(e)%sgn < 0.0_dp) then
          fraction = 1.0_dp / (1.0_dp - ratio(taunew(e), tau(e)))
          if (fraction < best) then
             best = fraction
             first_event = e
          end if
       end if
    end do
  end function first_event

end module events
