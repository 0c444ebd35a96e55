! Events of a run: the special points a continuation looks for, as a table
! built once from the settings. Each entry says which test function changes
! sign at the event, how it is located and what type the located point gets;
! the continuation only walks the table. New kinds of event (HB, HH, ...)
! are a new test function here and their rows in event_table.
module events
  use coathanger_kinds, only: dp
  use settings, only: settings_t
  use branch_record, only: ty_lp, ty_bp, ty_uz, ty_ep, ty_hb, ty_hh, ty_lp_ae, ty_bp_ae, ty_pd, ty_tr
  implicit none
  private

  ! Test functions.
  integer, parameter, public :: test_fold = 1, & ! dPAR(ICP(1))/ds
       test_det = 2, &                           ! sign of det of the bordered Jacobian
       test_par = 3, &                           ! sense * (PAR(ipar) - value)
       test_norm = 4, &                          ! sense * (L2 norm - value)
       test_hopf = 5, &                          ! Re lam of the complex eigenvalue nearest the axis
       test_hh = 6, &                            ! Re (lam_a - lam_b)^2, closest pair on/near the axis
       test_eigzero = 7, &                       ! Re lam0^2, lam0 the eigenvalue nearest 0
       test_pd = 8, &                            ! |mu| - 1, mu the negative real multiplier nearest -1
       test_tr = 9                               ! |mu| - 1, mu the complex multiplier nearest |mu| = 1
  ! The spectral tests, test_hopf .. test_tr (test_point_t%spec).
  integer, parameter, public :: nspectral = 5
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
  ! The spectral tests (spectrum_tests below) come with a flag: not
  ! defined means no definite sign (no eigenvalue qualifies, or the value is
  ! within the stability tolerance of 0), and a crossing is never seen there.
  type, public :: test_point_t
     real(dp) :: pdot1 = 0.0_dp, det_sign = 0.0_dp, log_det = 0.0_dp, l2norm = 0.0_dp
     ! test_hopf, test_hh, test_eigzero values (eigenvalues), test_pd, test_tr (multipliers)
     real(dp) :: spec(nspectral) = 0.0_dp
     logical :: spec_defined(nspectral) = .false.
  end type test_point_t

  ! An eigenvalue counts as off the imaginary axis (unstable if Re > 0) when
  ! |Re lam| > stab_rtol * max(1, |lam|); docs/engine.md says why 1e-6.
  real(dp), parameter, public :: stab_rtol = 1.0e-6_dp
  ! AUTO's tolerance for Floquet multipliers: |mu| > 1 + multiplier_tol is
  ! outside the unit circle (unstable).
  real(dp), parameter, public :: multiplier_tol = 1.0e-5_dp

  public :: event_table, evaluate_tests, first_event, ratio
  public :: uses_factorisation, mesh_dependent, singular_at_zero, spectral
  public :: spectrum_tests, count_unstable, stab_tol, multiplier_tests, unstable_multipliers

contains

  ! The events of a run, in the order ties are broken: LP, BP, HB, HH, the
  ! eigenvalue BP, the UZR values, RL0, RL1, A0, A1.
  subroutine event_table(st, table)
    type(settings_t), intent(in) :: st
    type(event_t), allocatable, intent(out) :: table(:)
    type(event_t) :: rows(9 + size(st%uzr_index))   ! LP, BP, HB, HH, eigenvalue BP (or PD, TR), RL0, RL1, A0, A1, UZRs
    logical :: det_bp, ae
    integer :: n, j, m
    n = 0
    ae = st%ips == 1
    ! Algebraic problems have AUTO's own type codes for LP and BP (2, 1).
    if (st%ilp > 0) call add(event_t('LP', merge(ty_lp_ae, ty_lp, ae), test_fold, locate_falsi, &
         0, 0, 0.0_dp, 1.0_dp, st%epss, st%stop_lp))
    ! As AUTO-07p: BVP branch points for |ISP| >= 2 except ISP = 4; for
    ! equilibria whenever ISP /= 0.
    det_bp = (ae .and. st%isp /= 0) .or. (.not. ae .and. abs(st%isp) >= 2 .and. abs(st%isp) /= 4)
    if (det_bp) call add(event_t('BP', merge(ty_bp_ae, ty_bp, ae), test_det, &
         locate_falsi, 0, 0, 0.0_dp, 1.0_dp, st%epss, st%stop_bp))
    ! The spectral events read each point's eigenvalues (continuation.f90
    ! point_spectrum): all those of F_u for equilibria, the NEIG nearest 0 of
    ! the declared linearisation for a BVP.
    if (st%ips == 2) then
       ! Periodic orbits: as AUTO with ISP = 2 (and 4), period doublings and
       ! tori from the Floquet multipliers (ISP = 1: computed, not tested).
       if (st%isp == 2 .or. st%isp == 4) then
          call add(event_t('PD', ty_pd, test_pd, locate_falsi, 0, 0, 0.0_dp, 1.0_dp, st%epss, 0))
          call add(event_t('TR', ty_tr, test_tr, locate_falsi, 0, 0, 0.0_dp, 1.0_dp, st%epss, 0))
       end if
    else if (ae) then
       ! Equilibria: AUTO's Hopf points (ISP /= 0 and /= 3); no HH (AUTO has
       ! no such event), BPs from the determinant.
       if (st%isp /= 0 .and. st%isp /= 3) call add(event_t('HB', ty_hb, test_hopf, locate_falsi, &
            0, 0, 0.0_dp, 1.0_dp, st%epss, 0))
    else if (st%neig > 0) then
       ! Hopf (AUTO's TY 3), Hamiltonian-Hopf (TY 13, coathanger's own code),
       ! and an eigenvalue through 0 as a BP where the determinant does not
       ! already give BPs.
       call add(event_t('HB', ty_hb, test_hopf, locate_falsi, 0, 0, 0.0_dp, 1.0_dp, st%epss, 0))
       call add(event_t('HH', ty_hh, test_hh, locate_falsi, 0, 0, 0.0_dp, 1.0_dp, st%epss, 0))
       if (.not. det_bp) call add(event_t('BP', ty_bp, test_eigzero, locate_falsi, 0, 0, 0.0_dp, &
            1.0_dp, st%epss, st%stop_bp))
    end if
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

  ! Tests read from the spectrum at the point.
  elemental logical function spectral(e)
    type(event_t), intent(in) :: e
    spectral = e%test >= test_hopf .and. e%test <= test_tr
  end function spectral

  pure real(dp) function stab_tol(lam)
    complex(dp), intent(in) :: lam
    stab_tol = stab_rtol * max(1.0_dp, abs(lam))
  end function stab_tol

  ! Eigenvalues with Re lam beyond the tolerance (each of a pair counts).
  pure integer function count_unstable(lam)
    complex(dp), intent(in) :: lam(:)
    integer :: i
    count_unstable = 0
    do i = 1, size(lam)
       if (real(lam(i)) > stab_tol(lam(i))) count_unstable = count_unstable + 1
    end do
  end function count_unstable

  ! The spectral test values at a point from its eigenvalues lam (any order;
  ! the pencil is real, so the set is closed under conjugation and only
  ! Im lam > 0 is looked at). clamp: a value within tolerance of 0 has no
  ! definite sign (detection); location reads the values unclamped.
  !  hopf: Re lam_h, lam_h the complex eigenvalue nearest the axis among those
  !    without a mirror image -conj(lam) in the set (in a Hamiltonian spectrum
  !    every eigenvalue has one: no Hopf test there, which would only see
  !    the roundoff of Re lam = 0 or the tie in a quadruple +-a + ib).
  !  hh: Re (lam_a - lam_b)^2 for the closest pair with Im > 0, defined only
  !    for a pair both on the axis (value -(gap)^2) or mirror images
  !    (+-a + ib, value 4a^2): a smooth function through the collision.
  !  eigzero: Re lam0^2 for the eigenvalue nearest 0 among those on the real
  !    or imaginary axis (a pair +-i mu: -mu^2; a real pair +-a: a^2). A real
  !    eigenvalue through 0 (damped) keeps lam0^2 > 0: that BP is the determinant's.
  pure subroutine spectrum_tests(lam, clamp, value, defined)
    complex(dp), intent(in) :: lam(:)
    logical, intent(in) :: clamp
    real(dp), intent(out) :: value(3)
    logical, intent(out) :: defined(3)
    integer :: i, j, n, ih, ia, ib, i0
    real(dp) :: best, d, tol
    logical :: mirrored, on_axis, mirror
    n = size(lam)
    value = 0.0_dp
    defined = .false.
    ! Hopf.
    ih = 0
    best = huge(1.0_dp)
    do i = 1, n
       if (.not. aimag(lam(i)) > stab_tol(lam(i))) cycle
       mirrored = .false.
       do j = 1, n
          if (j == i) cycle
          if (abs(lam(j) + conjg(lam(i))) <= stab_tol(lam(i))) mirrored = .true.
       end do
       if (mirrored) cycle
       if (abs(real(lam(i))) < best) then
          best = abs(real(lam(i)))
          ih = i
       end if
    end do
    if (ih > 0) then
       value(1) = real(lam(ih))
       defined(1) = .not. clamp .or. abs(value(1)) > stab_tol(lam(ih))
    end if
    ! Hamiltonian-Hopf.
    ia = 0; ib = 0
    best = huge(1.0_dp)
    do i = 1, n
       if (.not. aimag(lam(i)) > stab_tol(lam(i))) cycle
       do j = i + 1, n
          if (.not. aimag(lam(j)) > stab_tol(lam(j))) cycle
          d = abs(lam(i) - lam(j))
          if (d < best) then
             best = d; ia = i; ib = j
          end if
       end do
    end do
    if (ia > 0) then
       tol = max(stab_tol(lam(ia)), stab_tol(lam(ib)))
       on_axis = abs(real(lam(ia))) <= tol .and. abs(real(lam(ib))) <= tol
       mirror = abs(lam(ia) + conjg(lam(ib))) <= tol
       value(2) = real((lam(ia) - lam(ib))**2)
       if (on_axis .or. mirror) defined(2) = .not. clamp .or. abs(value(2)) > tol**2
    end if
    ! Eigenvalue through zero: among the eigenvalues on an axis (a complex
    ! lam0 would change the sign of Re lam0^2 on the diagonals).
    i0 = 0
    best = huge(1.0_dp)
    do i = 1, n
       if (abs(real(lam(i))) > stab_tol(lam(i)) .and. abs(aimag(lam(i))) > stab_tol(lam(i))) cycle
       if (abs(lam(i)) < best) then
          best = abs(lam(i)); i0 = i
       end if
    end do
    if (i0 > 0) then
       value(3) = real(lam(i0)**2)
       defined(3) = .not. clamp .or. abs(value(3)) > stab_rtol**2
    end if
  end subroutine spectrum_tests

  ! How many multipliers besides the trivial one (mu(1), floquet.f90's order)
  ! lie outside the unit circle: 0 is a stable orbit (AUTO's rule, PT < 0).
  pure integer function unstable_multipliers(mu)
    complex(dp), intent(in) :: mu(:)
    unstable_multipliers = count(abs(mu(2:)) > 1.0_dp + multiplier_tol)
  end function unstable_multipliers

  ! The tests of a periodic orbit's Floquet multipliers mu (the trivial one
  ! first, left out). value(1) PD: a real multiplier through -1 changes the
  ! sign of det(M + I) = prod (mu + 1), complex pairs giving |mu + 1|^2 > 0,
  ! so its sign is (-1)^(number of real mu < -1); the value has that sign
  ! (times -1) and the modulus ||mu| - 1| of the negative real multiplier
  ! nearest -1, or without one the distance |mu + 1| of the multiplier
  ! nearest -1: continuous where a pair meets on the negative axis and
  ! splits, one of the two leaving through -1 (|mu| - 1 itself is then
  ! undefined on one side). value(2) TR: |mu| - 1 for the multiplier with
  ! Im mu > 0 nearest the unit circle, undefined without one. With clamp,
  ! undefined within multiplier_tol of 0.
  pure subroutine multiplier_tests(mu, clamp, value, defined)
    complex(dp), intent(in) :: mu(:)
    logical, intent(in) :: clamp
    real(dp), intent(out) :: value(2)
    logical, intent(out) :: defined(2)
    integer :: i, ipd, itr, nout
    real(dp) :: tol, near
    value = 0.0_dp
    defined = .false.
    ipd = 0; itr = 0; nout = 0
    near = huge(1.0_dp)
    do i = 2, size(mu)
       tol = multiplier_tol * max(1.0_dp, abs(mu(i)))
       near = min(near, abs(mu(i) + 1.0_dp))
       if (abs(aimag(mu(i))) <= tol) then
          if (real(mu(i)) >= 0.0_dp) cycle
          if (real(mu(i)) < -1.0_dp) nout = nout + 1
          if (ipd == 0) then
             ipd = i
          else if (abs(mu(i) + 1.0_dp) < abs(mu(ipd) + 1.0_dp)) then
             ipd = i
          end if
       else if (aimag(mu(i)) > 0.0_dp) then
          if (itr == 0) then
             itr = i
          else if (abs(abs(mu(i)) - 1.0_dp) < abs(abs(mu(itr)) - 1.0_dp)) then
             itr = i
          end if
       end if
    end do
    if (size(mu) >= 2) then
       if (ipd > 0) near = abs(abs(mu(ipd)) - 1.0_dp)
       value(1) = merge(near, -near, mod(nout, 2) == 1)
       defined(1) = .not. clamp .or. abs(value(1)) > multiplier_tol
    end if
    if (itr > 0) then
       value(2) = abs(mu(itr)) - 1.0_dp
       defined(2) = .not. clamp .or. abs(value(2)) > multiplier_tol
    end if
  end subroutine multiplier_tests

  pure subroutine evaluate_tests(table, par, at, tau)
    type(event_t), intent(in) :: table(:)
    real(dp), intent(in) :: par(:)
    type(test_point_t), intent(in) :: at
    type(test_value), intent(out) :: tau(:)
    integer :: e
    do e = 1, size(table)
       select case (table(e)%test)
       case (test_hopf, test_hh, test_eigzero, test_pd, test_tr)
          tau(e) = plain(at%spec(table(e)%test - test_hopf + 1))
          if (.not. at%spec_defined(table(e)%test - test_hopf + 1)) then
             tau(e)%sgn = 0.0_dp
             tau(e)%logabs = -huge(1.0_dp)
          end if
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
