! Pseudo-arclength continuation of BVP solutions: Newton/Newton-chord on the
! bordered collocation system, step control, detection and location of the
! events of the run's event table (events.f90), branch switching. The
! settings come from settings.f90, the points go to branch_record.f90.
module continuation
  use coathanger_kinds, only: dp
  use problem_interface, only: problem_t
  use abd_solver, only: abd_system, abd_allocate, abd_factor, abd_solve, abd_reborder, &
       abd_null_vector
  use collocation, only: collocation_t, collocation_setup, collocation_set_mesh, &
       collocation_evaluate, node_block
  use mesh, only: adapt_and_interpolate, interpolate_solution, uniform_mesh
  use settings, only: settings_t, check_settings
  use branch_record, only: branch_record_t, record_point, retype_last, record_fail, &
       record_unlocated, l2norm, ty_regular, ty_labelled, ty_ep, ty_mx, &
       status_mx, status_nan, status_input, status_singular, status_cancelled
  use events, only: event_t, test_value, test_point_t, event_table, first_event, ratio, &
       events_evaluate => evaluate_tests, locate_pinned, uses_factorisation, mesh_dependent, &
       singular_at_zero, test_det, spectral, spectrum_tests, count_unstable, multiplier_tests, &
       unstable_multipliers, nspectral, stab_rtol
  use spectrum, only: linear_problem_t, pencil_t, eigen_result_t, assemble_pencil, &
       eigs_shift_invert, spec_ok, spec_singular, stability_check_t, check_rightmost, &
       verdict_undecided, verdict_stable, verdict_unstable
  use periodic, only: phase_t, phase_from_orbit, phase_from_tangent
  use floquet, only: floquet_multipliers
  use problem_interface, only: period_index
  use, intrinsic :: ieee_arithmetic, only: ieee_is_nan, ieee_is_finite
  implicit none
  private

  ! Start modes (engine.py START_*). start_hopf: a periodic run (IPS=2) from
  ! a Hopf point, the stationary orbit there with the tangent along the
  ! Hopf eigenvector (AUTO's start from an HB): the start is not corrected
  ! (the periodic BVP is singular at a stationary orbit, where the period
  ! is arbitrary) and the first step goes along the tangent.
  integer, parameter, public :: start_fresh = 0, start_with_tangent = 1, start_switch = 2, &
       start_fresh_restart = 3, start_hopf = 4

  ! A point on the branch with its unit tangent and its spectrum
  ! eig(1:nfound) (point_spectrum; nfound = -1: not computed, or failed).
  type :: point_t
     real(dp), allocatable :: u(:,:), par(:), udot(:,:), pdot(:)
     complex(dp), allocatable :: eig(:)
     integer :: nfound = -1
     ! Whether an eigenvalue lies right of the axis beyond eig (spectrum.f90
     ! check_rightmost; exact for equilibria), and how many such are known.
     integer :: verdict = verdict_undecided, nright = 0
  end type point_t

  ! Shifts tried in turn for a point's spectrum: 0 is singular exactly at a
  ! zero eigenvalue (a BP), and the others are off both axes.
  complex(dp), parameter :: spectrum_shifts(3) = [(0.0_dp, 0.0_dp), (1.0e-3_dp, 1.3e-3_dp), &
       (-0.07_dp, 0.11_dp)]
  ! Arnoldi's relative Ritz tolerance for the spectra along a run.
  real(dp), parameter :: spectrum_tol = 1.0e-12_dp

  type :: workspace_t
     type(collocation_t) :: col
     type(abd_system) :: sys
     real(dp), allocatable :: r_coll(:,:), r_bc(:), r_dense(:), dx(:,:), dxp(:)
     real(dp), allocatable :: cu(:,:), cp(:)
     real(dp) :: beta = 0.0_dp
     integer :: nfpar = 0, ndense = 0, nevents = 0
     type(event_t), allocatable :: events(:)
     integer :: nnewton = 0, nfactor = 0
     ! Steps may start from the last step's Jacobian (only re-bordered with
     ! the new continuation row) when no test reads the factorisation.
     logical :: reuse_allowed = .false.
     ! The last Newton solve ended with a Jacobian evaluated at the iterate
     ! its last correction (<= EPSU) started from: the factorisation is
     ! that of the converged point, as a refactorisation there would give.
     logical :: factor_at_solution = .false.
     ! The problem's linearisation (NEIG > 0), and the spectra that failed.
     type(linear_problem_t) :: lp
     integer :: neig = 0, nspecfail = 0
     character(len=256) :: specwhy = ''
     ! Periodic orbits (IPS=2): the phase condition's reference orbit.
     logical :: periodic = .false.
     type(phase_t) :: phase
     ! and the basis the Floquet multipliers' sweeps converged to at the
     ! last orbit, the next one's start
     real(dp), allocatable :: floquet_basis(:,:)
  end type workspace_t

  public :: run_branch

  ! Jacobian reuse across steps (no test reading the factorisation): the
  ! next step reuses it if this one converged within reuse_max_its
  ! iterations; a reused one is dropped when the u or the parameter
  ! correction shrinks by less than reuse_contraction.
  integer, parameter :: reuse_max_its = 2
  real(dp), parameter :: reuse_contraction = 0.2_dp
  ! A converged correction below exact_correction * EPSU (EPSL) leaves the
  ! factorisation it was computed with as that of the solution.
  real(dp), parameter :: exact_correction = 1.0e-2_dp

contains

  ! ---------------------------------------------------------------- driver

  ! One run. cancel(1) /= 0, set by the caller while the run goes on (Python's
  ! Ctrl-C, from another thread), ends it before the next step with status
  ! cancelled, keeping the branch so far.
  ! lp: the problem's linearisation (read with NEIG > 0; has_lin says whether
  ! the problem declares one).
  subroutine run_branch(prob, st, mode, ntst0, ncol0, t0, u0, par0, udot0, pdot0, label0, cancel, rec, &
       lp, has_lin)
    type(problem_t), intent(in) :: prob
    type(linear_problem_t), intent(in) :: lp
    logical, intent(in) :: has_lin
    type(settings_t), intent(in) :: st
    integer, intent(in) :: mode, ntst0, ncol0, label0
    real(dp), intent(in) :: t0(:), u0(:,:), par0(:), udot0(:,:), pdot0(:)
    integer, volatile :: cancel(:)   ! read, never written: volatile, as another thread sets it
    type(branch_record_t), intent(inout) :: rec
    type(workspace_t) :: ws
    type(point_t) :: x, xnew, xstar
    type(test_value), allocatable :: tau(:), taunew(:), taustar(:)
    real(dp) :: ds
    integer :: lab, pt, nit, ev, steps_since_adapt, info, istep, sty, ie
    integer, allocatable :: nfound(:)
    logical :: ok, stop_now, pinned, confirm, unlocated, reuse_next, no_reference, skip_first
    ! x's (xnew's) tests came from a factorisation at the point itself (an
    ! exact predictor), bordered with the row of the step to it; the dot
    ! product of that row's tangent with the point's own (normalised)
    logical :: x_exact, xnew_exact
    real(dp) :: x_dot, xnew_dot
    type(point_t) :: xa
    type(test_value), allocatable :: told(:)
    integer :: last_event, located
    character(len=256) :: why
    character(len=512) :: why_long

    call check_settings(st, prob%ndim, prob%nbc, prob%nint, prob%npar, ntst0, ncol0, t0, u0, par0, &
         ok, why_long)
    if (.not. ok) then
       call record_fail(rec, status_input, why_long)
       return
    end if
    if (prob%algebraic .and. st%neig > 0) then
       call record_fail(rec, status_input, 'NEIG > 0 asks for the spectrum of a linearisation, but '// &
            'equilibria (IPS=1) always have all NDIM eigenvalues of F_u: NEIG applies to BVPs')
       return
    end if
    if (st%neig > 0 .and. .not. has_lin) then
       call record_fail(rec, status_input, 'NEIG > 0 asks for the spectrum at every point, but the '// &
            'problem declares no linearisation')
       return
    end if
    if (st%neig > 0) then
       if (lp%ndim /= prob%ndim .or. lp%npar > prob%npar) then
          call record_fail(rec, status_input, 'the linearisation is not about this problem (NDIM or NPAR differ)')
          return
       end if
    end if
    if (prob%periodic) then
       if (st%neig > 0) then
          call record_fail(rec, status_input, 'NEIG > 0 asks for the spectrum of a linearisation, but '// &
               'periodic orbits (IPS=2) have their Floquet multipliers: NEIG applies to BVPs')
          return
       end if
       if (.not. (par0(period_index) > 0.0_dp)) then
          write (why_long, '(a,es12.5,a)') 'the period PAR(11) = ', par0(period_index), &
               ' of the starting orbit must be > 0'
          call record_fail(rec, status_input, why_long)
          return
       end if
    end if
    if (mode == start_hopf .and. .not. prob%periodic) then
       call record_fail(rec, status_input, 'the start from a Hopf point is for periodic orbits (IPS=2)')
       return
    end if
    ws%lp = lp
    ws%periodic = prob%periodic
    ! Eigenvalues per point: all NDIM of F_u for equilibria, the NDIM
    ! Floquet multipliers for periodic orbits, else NEIG.
    ws%neig = merge(prob%ndim, st%neig, prob%algebraic .or. prob%periodic)
    call workspace_setup(ws, prob, st)
    call start_point(ws, prob, st, ntst0, ncol0, t0, u0, par0, udot0, pdot0, x)
    lab = label0
    pt = 1
    ds = st%ds
    allocate(tau(ws%nevents), taunew(ws%nevents), taustar(ws%nevents), told(ws%nevents))
    allocate(nfound(ws%nevents))
    nfound = 0
    last_event = 0
    reuse_next = .false.
    x_exact = .false.
    x_dot = 1.0_dp
    ! From a Hopf point the first step gives the reference test values.
    no_reference = mode == start_hopf
    ! After a branch switch the start is a branch point, where the bordered
    ! Jacobian is singular whatever its border: the signs of its tests are
    ! roundoff, so the first step detects nothing (AUTO's first step neither).
    skip_first = mode == start_switch
    if (ws%periodic) then
       if (mode == start_hopf) then
          ! oriented as the first step (along DS's sign), whose orbit's
          ! derivative is the next reference: the phase row, and with it
          ! the determinant's sign (the BP test), keeps its orientation
          call phase_from_tangent(prob, x%u, x%par, sign(1.0_dp, st%ds) * x%udot, ws%phase)
       else
          call phase_from_orbit(prob, x%u, x%par, ws%phase)
       end if
    end if

    select case (mode)
    case (start_hopf)
       ! The stationary orbit with its tangent, as given (pdot = 0).
       continue
    case (start_fresh, start_fresh_restart)
       call set_parameter_row(ws, st, x, 1)
       call newton(ws, prob, st, x, nit, ok, why, refactor=.true.)
       if (.not. ok) then
          call record_fail(rec, status_mx, 'starting solution did not converge: '//trim(why))
          return
       end if
       call tangent(ws, x)
       if (abs(x%pdot(1)) > 0.0_dp) then
          if (x%pdot(1) < 0.0_dp) call flip(x)
       end if
    case (start_with_tangent)
       call normalise(ws, st, x)
       call set_arclength_row(ws, st, x, 0.0_dp)
       call newton(ws, prob, st, x, nit, ok, why, refactor=.true.)
       if (.not. ok) then
          call record_fail(rec, status_mx, 'restart solution did not converge: '//trim(why))
          return
       end if
       call tangent(ws, x)
    case (start_switch)
       call switch_direction(ws, prob, st, x, ok, why)
       if (.not. ok) then
          call record_fail(rec, status_singular, 'branch switching failed: '//trim(why))
          return
       end if
    case default
       call record_fail(rec, status_input, 'unknown start mode')
       return
    end select
    call normalise(ws, st, x)
    ! (the stationary orbit at an HB has no tests, no multipliers of its own
    ! and no stability: as AUTO, none are computed there)
    if (.not. no_reference) then
       ! Reference test values with the continuation row the steps will use:
       ! the Jacobian at x is factored, only the border row is new.
       call set_arclength_row(ws, st, x, 0.0_dp)
       call reborder(ws, ok, why)
       if (.not. ok) then
          call record_fail(rec, merge(status_nan, status_singular, index(why, 'NaN') > 0), &
               'could not factor the Jacobian at the starting point: '//trim(why))
          return
       end if
       call point_spectrum(ws, prob, st, x)
       call evaluate_tests(ws, st, x, tau)
    end if
    ! As in AUTO-07p: a fresh start is EP with the first label; a restart's
    ! first point repeats a stored solution and is not labelled again.
    if (mode == start_fresh) then
       call record(ws, rec, x, pt, ty_ep, lab, 0, 0.0_dp, .true.)
    else
       call record(ws, rec, x, pt, ty_regular, lab, 0, 0.0_dp, .false.)
    end if

    steps_since_adapt = 0
    istep = 0
    do
       if (pt >= st%nmx) then
          call retype_last(rec, x%u, x%par, x%udot, x%pdot, ws%col%t, ty_ep, lab)
          exit
       end if
       if (cancel(1) /= 0) then
          ! Ended like NMX (the last point an EP, stored), with its own status.
          call retype_last(rec, x%u, x%par, x%udot, x%pdot, ws%col%t, ty_ep, lab)
          write (rec%message, '(a,i0,a)') 'cancelled after point ', pt, ' (interrupted)'
          rec%status = status_cancelled
          exit
       end if
       ! The phase condition against the last accepted orbit (from a Hopf
       ! point, the first step keeps the tangent's reference).
       if (ws%periodic .and. .not. (no_reference .and. istep == 0)) &
            call phase_from_orbit(prob, x%u, x%par, ws%phase)
       ! Predictor-corrector step, halving the step on failure.
       do
          call copy_point(x, xnew)
          xnew%u = x%u + ds * x%udot
          xnew%par(st%icp) = x%par(st%icp) + ds * x%pdot
          call set_arclength_row(ws, st, x, ds)
          ok = .false.
          if (reuse_next) then
             ! Chord iterations with the last Jacobian, bordered with this
             ! step's row; on slow convergence, a fresh Jacobian below.
             call reborder(ws, ok, why)
             if (ok) call newton(ws, prob, st, xnew, nit, ok, why, reuse=.true.)
             if (.not. ok) then
                xnew%u = x%u + ds * x%udot
                xnew%par = x%par
                xnew%par(st%icp) = x%par(st%icp) + ds * x%pdot
             end if
          end if
          if (.not. ok) then
             call newton(ws, prob, st, xnew, nit, ok, why)
          end if
          if (ok) exit
          reuse_next = .false.
          ds = 0.5_dp * ds
          ! Written so that a NaN step ends the halving too.
          if (.not. (abs(ds) >= st%dsmin)) then
             call end_mx('no convergence at point ', ' with the step at DSMIN')
             return
          end if
       end do
       istep = istep + 1
       xnew_exact = ws%factor_at_solution
       call tangent(ws, xnew)
       call normalise(ws, st, xnew)
       xnew_dot = inner(ws, st, x, xnew)
       call point_spectrum(ws, prob, st, xnew)
       call evaluate_tests(ws, st, xnew, taunew)
       ev = detect(ws, tau, taunew, x, xnew)
       if (no_reference .or. skip_first) then
          ! No test values at the start: the first point gives them.
          ev = 0
          no_reference = .false.
          skip_first = .false.
       end if
       confirm = .false.
       if (ev /= 0) confirm = uses_factorisation(ws%events(ev))
       if (confirm) then
          ! The step's LP and BP tests came from the factorisation Newton last made (at
          ! the predictor with NWTN = 1): confirm the crossing with both ends
          ! refactored at their converged points, the function locate uses.
          ! An end whose factorisation was at the point itself needs none.
          told = tau
          if (x_exact) then
             ! Only the border row differs (x's own tangent instead of the
             ! one before): the determinant is linear in the last row, with
             ! the cofactors along the null vector of G_X, x's tangent, so it
             ! scales by (new row . x') / (old row . x') = 1 / x_dot; the
             ! tangent, hence the LP test, is the same.
             do ie = 1, ws%nevents
                if (ws%events(ie)%test == test_det .and. tau(ie)%sgn /= 0.0_dp) then
                   tau(ie)%logabs = tau(ie)%logabs - log(abs(x_dot))
                   tau(ie)%sgn = tau(ie)%sgn * sign(1.0_dp, x_dot)
                end if
             end do
          else
             call set_arclength_row(ws, st, x, 0.0_dp)
             call refactor(ws, prob, st, x, ok, why)
             if (.not. ok) then
                call end_mx('could not factor the Jacobian to confirm an event, at point ', '')
                return
             end if
             call copy_point(x, xa)
             call tangent(ws, xa)
             call normalise(ws, st, xa)
             call evaluate_tests(ws, st, xa, tau)
          end if
          ! A point just located keeps the side its event was passed to.
          if (last_event > 0) tau(last_event) = told(last_event)
          if (.not. xnew_exact) then
             call set_arclength_row(ws, st, x, ds)
             call refactor(ws, prob, st, xnew, ok, why)
             if (.not. ok) then
                call end_mx('could not factor the Jacobian after a step to confirm an event, at point ', '')
                return
             end if
             call tangent(ws, xnew)
             call normalise(ws, st, xnew)
             call evaluate_tests(ws, st, xnew, taunew)
             xnew_exact = .true.
             xnew_dot = inner(ws, st, x, xnew)
          end if
          ev = detect(ws, tau, taunew, x, xnew)
       end if
       located = last_event
       last_event = 0

       stop_now = .false.
       ! Reuse the Jacobian on the next step while Newton converges fast
       ! (not after an event: location and confirmation refactor elsewhere).
       reuse_next = ws%reuse_allowed .and. ev == 0 .and. .not. confirm .and. nit <= reuse_max_its
       ! Locate the first event of the step; one that cannot be located (or a
       ! spectral test that only jumped) is passed, and the next event crossed
       ! in the same step, if any, is taken instead.
       unlocated = .false.
       pinned = .false.
       do while (ev /= 0)
          pinned = ws%events(ev)%method == locate_pinned
          if (pinned) call locate_value(ws, prob, st, x, ds, tau(ev), taunew(ev), &
               ws%events(ev)%kfree, ws%events(ev)%value, xstar, pinned)
          if (pinned) exit
          ! (at a point just located, its event's value there is the far side's)
          call locate(ws, prob, st, ev, x, ds, tau(ev), taunew(ev), located /= ev, xstar, info, why)
          if (info /= 2 .and. info /= 3) exit
          if (info == 2) then
             write (why_long, '(a,a,i0,a,i0,a,es12.5,a,es12.5,a)') trim(ws%events(ev)%name), &
                  ' between points ', pt, ' and ', pt + 1, ' (PAR(ICP(1)) = ', &
                  x%par(st%icp(1)), ' .. ', xnew%par(st%icp(1)), ') not located: '//trim(why)
             call record_unlocated(rec, why_long)
             unlocated = .true.
          end if
          tau(ev) = taunew(ev)
          ev = detect(ws, tau, taunew, x, xnew)
       end do
       if (ev == 0) then
          ! No event, or none located: go on from the step's converged end,
          ! labelled after an event not located so that a restart can start
          ! next to it.
          call move_point(xnew, x)
          tau = taunew
          x_exact = xnew_exact
          x_dot = xnew_dot
          last_event = 0
          pt = pt + 1
          sty = ty_regular
          if (st%npr > 0) then
             if (mod(pt, st%npr) == 0) sty = ty_labelled
          end if
          if (unlocated) sty = ty_labelled
          call record(ws, rec, x, pt, sty, lab, nit, ds, sty /= ty_regular)
       else
          ! At a BP the bordered system is singular, and a pinned parameter
          ! row says nothing about the tangent: keep the old tangent.
          if (singular_at_zero(ws%events(ev)) .or. pinned) then
             xstar%udot = x%udot
             xstar%pdot = x%pdot
          end if
          call evaluate_tests(ws, st, xstar, taustar)
          if (pinned) then
             ! That factorisation had the parameter row: BP and LP tests keep
             ! the values of x (no crossing was found before this event).
             where (uses_factorisation(ws%events)) taustar = tau
          end if
          ! The located event counts as crossed.
          taustar(ev) = taunew(ev)
          call move_point(xstar, x)
          tau = taustar
          x_exact = .false.
          last_event = ev
          pt = pt + 1
          sty = ws%events(ev)%ty
          call record(ws, rec, x, pt, sty, lab, nit, ds, .true.)
          nfound(ev) = nfound(ev) + 1
          if (ws%events(ev)%stop_after > 0) stop_now = nfound(ev) >= ws%events(ev)%stop_after
       end if
       if (stop_now) exit
       call after_step()
    end do
    call finish(ws, rec)
  contains

    ! Step control and mesh adaption after a step (ev: the event located, or 0).
    subroutine after_step()
      if (st%iads > 0) then
         if (mod(istep, st%iads) == 0) ds = adapted_step(st, ds, nit)
      end if
      if (st%iad > 0) then
         steps_since_adapt = steps_since_adapt + 1
         ! Not at a located event: its test value is ~0 with either sign.
         if (steps_since_adapt >= st%iad .and. ev == 0) then
            steps_since_adapt = 0
            call adapt(ws, prob, st, x, tau)
            reuse_next = .false.   ! the factors are of the old mesh
            x_exact = .false.
         end if
      end if
    end subroutine after_step

    ! The run ends with an MX point, a copy of the last converged point x;
    ! the message: what, the MX point's number and parameter, tail, why.
    subroutine end_mx(what, tail)
      character(len=*), intent(in) :: what, tail
      pt = pt + 1
      call record(ws, rec, x, pt, ty_mx, lab, nit, ds, .true.)
      write (rec%message, '(a,i0,a,es12.5,a)') what, pt, ' (PAR(ICP(1)) = ', x%par(st%icp(1)), ')'
      rec%message = trim(rec%message)//tail//': '//trim(why)
      rec%status = status_mx
      call finish(ws, rec)
    end subroutine end_mx
  end subroutine run_branch

  subroutine finish(ws, rec)
    type(workspace_t), intent(in) :: ws
    type(branch_record_t), intent(inout) :: rec
    rec%nnewton = ws%nnewton
    rec%nfactor = ws%nfactor
    rec%nspecfail = ws%nspecfail
    rec%specwhy = ws%specwhy
  end subroutine finish

  subroutine workspace_setup(ws, prob, st)
    type(workspace_t), intent(inout) :: ws
    type(problem_t), intent(in) :: prob
    type(settings_t), intent(in) :: st
    real(dp) :: t(st%ntst + 1)
    integer :: nnodes, ncoll
    call uniform_mesh(st%ntst, t)
    call collocation_setup(ws%col, prob%ndim, st%ntst, st%ncol, t)
    ws%nfpar = size(st%icp)
    ws%ndense = prob%nint + 1
    call abd_allocate(ws%sys, prob%ndim, st%ntst, st%ncol, ws%nfpar, prob%nbc, ws%ndense)
    nnodes = ws%col%nnodes
    ncoll = st%ncol * prob%ndim
    allocate(ws%r_coll(ncoll, st%ntst), ws%r_bc(prob%nbc), ws%r_dense(ws%ndense))
    allocate(ws%dx(prob%ndim, nnodes), ws%dxp(ws%nfpar), ws%cu(prob%ndim, nnodes), ws%cp(ws%nfpar))
    call event_table(st, ws%events)
    ws%nevents = size(ws%events)
    ws%sys%want_det = any(ws%events%test == test_det)
    ws%reuse_allowed = .not. any(uses_factorisation(ws%events))
  end subroutine workspace_setup

  ! The starting point on the run's discretisation (interpolated if needed).
  subroutine start_point(ws, prob, st, ntst0, ncol0, t0, u0, par0, udot0, pdot0, x)
    type(workspace_t), intent(inout) :: ws
    type(problem_t), intent(in) :: prob
    type(settings_t), intent(in) :: st
    integer, intent(in) :: ntst0, ncol0
    real(dp), intent(in) :: t0(:), u0(:,:), par0(:), udot0(:,:), pdot0(:)
    type(point_t), intent(out) :: x
    real(dp) :: t(st%ntst + 1)
    integer :: nnodes
    nnodes = ws%col%nnodes
    allocate(x%u(prob%ndim, nnodes), x%udot(prob%ndim, nnodes), x%par(prob%npar), x%pdot(ws%nfpar))
    x%par = par0
    x%pdot = pdot0
    if (ntst0 == st%ntst) then
       t = t0
    else
       call uniform_mesh(st%ntst, t)
    end if
    call collocation_set_mesh(ws%col, t)
    call interpolate_solution(prob%ndim, ntst0, ncol0, t0, u0, st%ntst, st%ncol, t, x%u)
    call interpolate_solution(prob%ndim, ntst0, ncol0, t0, udot0, st%ntst, st%ncol, t, x%udot)
  end subroutine start_point

  ! ---------------------------------------------------------- linear algebra

  ! Continuation row: <thu udot, u - u_ref> + <thl pdot, p - p_ref> = ds.
  subroutine set_arclength_row(ws, st, x, ds)
    type(workspace_t), intent(inout) :: ws
    type(settings_t), intent(in) :: st
    type(point_t), intent(in) :: x
    real(dp), intent(in) :: ds
    integer :: i
    do i = 1, ws%col%nnodes
       ws%cu(:, i) = ws%col%wnode(i) * st%thu * x%udot(:, i)
    end do
    ws%cp = st%thl(st%icp) * x%pdot
    ws%beta = sum(ws%cu * x%u) + sum(ws%cp * x%par(st%icp)) + ds
  end subroutine set_arclength_row

  ! Row fixing the k-th free parameter at its current value.
  subroutine set_parameter_row(ws, st, x, k)
    type(workspace_t), intent(inout) :: ws
    type(settings_t), intent(in) :: st
    type(point_t), intent(in) :: x
    integer, intent(in) :: k
    ws%cu = 0.0_dp
    ws%cp = 0.0_dp
    ws%cp(k) = 1.0_dp
    ws%beta = x%par(st%icp(k))
  end subroutine set_parameter_row

  ! Residual (and, with jacobian, the factored matrix) at x, border row included.
  subroutine evaluate_system(ws, prob, st, x, jacobian, info)
    type(workspace_t), intent(inout) :: ws
    type(problem_t), intent(in) :: prob
    type(settings_t), intent(in) :: st
    type(point_t), intent(in) :: x
    logical, intent(in) :: jacobian
    integer, intent(out) :: info
    integer :: nd
    nd = ws%ndense
    if (ws%periodic) then
       call collocation_evaluate(ws%col, prob, x%u, x%par, st%icp, jacobian, ws%sys, &
            ws%r_coll, ws%r_bc, ws%r_dense, ws%phase)
    else
       call collocation_evaluate(ws%col, prob, x%u, x%par, st%icp, jacobian, ws%sys, &
            ws%r_coll, ws%r_bc, ws%r_dense)
    end if
    ws%r_dense(nd) = sum(ws%cu * x%u) + sum(ws%cp * x%par(st%icp)) - ws%beta
    info = 0
    if (.not. jacobian) return
    call put_border_row(ws, ws%sys%dense_int, ws%sys%dense_mesh, ws%sys%dense_p)
    ! A NaN in the matrix surfaces as a NaN determinant or correction.
    call abd_factor(ws%sys, info)
    if (ieee_is_nan(ws%sys%log_det)) info = -2
    ws%nfactor = ws%nfactor + 1
  end subroutine evaluate_system

  ! The continuation row (ws%cu, ws%cp) as the last dense row.
  subroutine put_border_row(ws, dense_int, dense_mesh, dense_p)
    type(workspace_t), intent(in) :: ws
    real(dp), intent(inout) :: dense_int(:,:,:), dense_mesh(:,:,0:), dense_p(:,:)
    integer :: i, kind, j, c, nd, ndim
    nd = ws%ndense
    ndim = size(ws%cu, 1)
    dense_mesh(nd, :, :) = 0.0_dp
    do i = 1, ws%col%nnodes
       call node_block(ws%col, i, kind, j, c)
       if (kind == 0) then
          dense_mesh(nd, :, j) = ws%cu(:, i)
       else
          dense_int(nd, c + 1:c + ndim, j) = ws%cu(:, i)
       end if
    end do
    dense_p(nd, :) = ws%cp
  end subroutine put_border_row

  ! The factored Jacobian bordered with the current continuation row
  ! (abd_reborder); not ok if the final system is singular.
  subroutine reborder(ws, ok, why)
    type(workspace_t), intent(inout) :: ws
    logical, intent(out) :: ok
    character(len=*), intent(out) :: why
    integer :: info
    call put_border_row(ws, ws%sys%dense_int0, ws%sys%dense_mesh0, ws%sys%dense_p0)
    call abd_reborder(ws%sys, info)
    if (ieee_is_nan(ws%sys%log_det)) info = -2
    ok = info == 0 .or. info == -1
    why = ''
    if (info == -2) why = 'NaN in the Jacobian'
    if (info > 0) why = 'no factorisation to border'
  end subroutine reborder

  ! Factor the system at x with its current border row; not ok on a NaN or
  ! a singular elimination panel (an exactly singular final system, a BP
  ! hit exactly, is ok: its determinant is 0).
  subroutine refactor(ws, prob, st, x, ok, why)
    type(workspace_t), intent(inout) :: ws
    type(problem_t), intent(in) :: prob
    type(settings_t), intent(in) :: st
    type(point_t), intent(in) :: x
    logical, intent(out) :: ok
    character(len=*), intent(out) :: why
    integer :: info
    call evaluate_system(ws, prob, st, x, .true., info)
    ok = .false.
    if (residual_has_nan(ws) .or. info == -2) then
       why = 'NaN in the equations or their Jacobian'
    else if (info /= 0 .and. info /= -1) then
       why = 'singular Jacobian'
    else
       ok = .true.
       why = ''
    end if
  end subroutine refactor

  logical function residual_has_nan(ws)
    type(workspace_t), intent(in) :: ws
    residual_has_nan = any(ieee_is_nan(ws%r_coll)) .or. any(ieee_is_nan(ws%r_bc)) &
         .or. any(ieee_is_nan(ws%r_dense))
  end function residual_has_nan

  ! Newton (Jacobian updated in the first NWTN iterations, chord after) on the
  ! bordered system; with refactor, the factorisation is that of the converged point.
  subroutine newton(ws, prob, st, x, nit, ok, why, refactor, near_singular, reuse)
    type(workspace_t), intent(inout) :: ws
    type(problem_t), intent(in) :: prob
    type(settings_t), intent(in) :: st
    type(point_t), intent(inout) :: x
    integer, intent(out) :: nit
    logical, intent(out) :: ok
    character(len=*), intent(out) :: why
    logical, intent(in), optional :: refactor
    ! Near a branch point Newton converges only linearly: full Newton, four
    ! times ITNW iterations there, and more while each correction still
    ! shrinks steadily (a linear rate; a tight EPSU can need ~40), up to
    ! max_singular_iterations.
    logical, intent(in), optional :: near_singular
    ! Chord iterations on the factorisation in place (an earlier point's
    ! Jacobian, re-bordered): see reused_chord_verdict.
    logical, intent(in), optional :: reuse
    integer, parameter :: max_singular_iterations = 200
    real(dp), parameter :: linear_rate = 0.95_dp
    integer :: it, info, itmax, itcap, njac, stalled, verdict
    real(dp) :: du, dp_, umax, pmax, best_du, du_last, dp_last, du_prev
    logical :: jac, chord_only
    ok = .false.
    why = ''
    nit = 0
    itmax = st%itnw
    njac = max(1, st%nwtn)
    best_du = huge(1.0_dp)
    stalled = 0
    ws%factor_at_solution = .false.
    chord_only = .false.
    if (present(reuse)) chord_only = reuse
    if (chord_only) njac = 0
    du_last = huge(1.0_dp)
    dp_last = huge(1.0_dp)
    itcap = itmax
    if (present(near_singular)) then
       if (near_singular) then
          itmax = 4 * st%itnw
          itcap = max(itmax, max_singular_iterations)
          njac = itcap
       end if
    end if
    du_prev = huge(1.0_dp)
    do it = 1, itcap
       jac = it <= njac
       call evaluate_system(ws, prob, st, x, jac, info)
       if (residual_has_nan(ws)) then
          why = 'NaN in the right-hand side, boundary or integral conditions'
          return
       end if
       if (info == -2) then
          why = 'NaN in the Jacobian'
          return
       end if
       ! An exactly singular final system (a branch point hit exactly) is
       ! solved with its free unknown fixed: Newton converges in the others.
       if (info /= 0 .and. info /= -1) then
          why = 'singular Jacobian'
          return
       end if
       call abd_solve(ws%sys, ws%r_coll, ws%r_bc, ws%r_dense, ws%dx, ws%dxp)
       ws%nnewton = ws%nnewton + 1
       nit = it
       if (any(ieee_is_nan(ws%dx)) .or. any(ieee_is_nan(ws%dxp))) then
          why = 'NaN in the Newton correction'
          return
       end if
       x%u = x%u - ws%dx
       x%par(st%icp) = x%par(st%icp) - ws%dxp
       umax = maxval(abs(x%u))
       pmax = maxval(abs(x%par(st%icp)))
       du = maxval(abs(ws%dx)) / (1.0_dp + umax)
       dp_ = maxval(abs(ws%dxp)) / (1.0_dp + pmax)
       ! Next to a branch point roundoff, amplified by the near-singular
       ! matrix, floors the corrections above EPSU: there a correction that
       ! has stopped shrinking counts as converged once it is below 1e4 EPSU.
       if (itmax > st%itnw) then
          if (du < 0.5_dp * best_du) then
             best_du = du
             stalled = 0
          else
             stalled = stalled + 1
          end if
          if (stalled >= 3 .and. du <= 1.0e4_dp * st%epsu .and. dp_ <= 1.0e4_dp * st%epsl) then
             du = 0.0_dp
             dp_ = 0.0_dp
          end if
       end if
       if (chord_only) then
          verdict = reused_chord_verdict(st, it, du, dp_, du_last, dp_last)
          if (verdict < 0) then
             why = 'slow chord convergence with a reused Jacobian'
             return
          end if
          du_last = du
          dp_last = dp_
          if (verdict == 0) cycle
       end if
       if (it >= itmax .and. .not. (du <= st%epsu .and. dp_ <= st%epsl)) then
          if (.not. du <= linear_rate * du_prev) exit
       end if
       du_prev = du
       if (du <= st%epsu .and. dp_ <= st%epsl) then
          ! A Jacobian evaluated this iteration, moved by a roundoff-sized
          ! correction (an exact predictor): that of the converged point.
          ws%factor_at_solution = jac .and. du <= exact_correction * st%epsu &
               .and. dp_ <= exact_correction * st%epsl
          ! Regular steps reuse the last factorisation (as AUTO does) for
          ! the tangent and the tests; event location refactors here.
          ok = .true.
          if (.not. present(refactor)) return
          if (.not. refactor) return
          if (ws%factor_at_solution) return
          call evaluate_system(ws, prob, st, x, .true., info)
          if (residual_has_nan(ws) .or. info == -2) then
             why = 'NaN at the converged point'
             return
          end if
          ok = info == 0 .or. info == -1
          if (.not. ok) why = 'singular Jacobian at the converged point'
          return
       end if
    end do
    write (why, '(a,i0,a,es9.2,a,es9.2)') 'Newton did not converge in ', nit, &
         ' iterations (ITNW); last relative corrections u ', du, ', par ', dp_
  end subroutine newton

  ! Chord iterations on a reused Jacobian (an earlier point's) converge
  ! linearly, at a rate rho that can be poor for one component (the
  ! parameter next to a branch point) while the other converges: after
  ! iteration it, -1 give up (a correction above roundoff, exact_correction
  ! EPSU or EPSL, that did not shrink by reuse_contraction), 0 go on,
  ! 1 converged: both remaining errors, estimated rho/(1 - rho) times the
  ! last correction, below exact_correction EPSU (EPSL), about what a fresh
  ! Jacobian's last correction leaves.
  integer function reused_chord_verdict(st, it, du, dp_, du_last, dp_last) result(verdict)
    type(settings_t), intent(in) :: st
    integer, intent(in) :: it
    real(dp), intent(in) :: du, dp_, du_last, dp_last
    logical :: u_done, p_done
    verdict = -1
    if (it > 1) then
       if (du > exact_correction * st%epsu .and. du > reuse_contraction * du_last) return
       if (dp_ > exact_correction * st%epsl .and. dp_ > reuse_contraction * dp_last) return
    end if
    verdict = 0
    if (it == 1) then
       ! No rate yet: converged only if the predictor was exact.
       u_done = du <= exact_correction * st%epsu
       p_done = dp_ <= exact_correction * st%epsl
    else
       u_done = remaining(du, du_last) <= exact_correction * st%epsu
       p_done = remaining(dp_, dp_last) <= exact_correction * st%epsl
    end if
    if (u_done .and. p_done) verdict = 1
  contains
    real(dp) function remaining(d, d_last)
      real(dp), intent(in) :: d, d_last
      real(dp) :: rho
      remaining = d
      if (d_last <= 0.0_dp) return
      rho = min(d / d_last, reuse_contraction)
      remaining = rho / (1.0_dp - rho) * d
    end function remaining
  end function reused_chord_verdict

  ! Tangent from the current factorisation: G_X z = 0, border row . z = 1.
  subroutine tangent(ws, x)
    type(workspace_t), intent(inout) :: ws
    type(point_t), intent(inout) :: x
    ws%r_coll = 0.0_dp
    ws%r_bc = 0.0_dp
    ws%r_dense = 0.0_dp
    ws%r_dense(ws%ndense) = 1.0_dp
    call abd_solve(ws%sys, ws%r_coll, ws%r_bc, ws%r_dense, x%udot, x%pdot)
  end subroutine tangent

  subroutine normalise(ws, st, x)
    type(workspace_t), intent(in) :: ws
    type(settings_t), intent(in) :: st
    type(point_t), intent(inout) :: x
    real(dp) :: nrm
    integer :: i
    nrm = 0.0_dp
    do i = 1, ws%col%nnodes
       nrm = nrm + ws%col%wnode(i) * sum(st%thu * x%udot(:, i)**2)
    end do
    nrm = sqrt(nrm + sum(st%thl(st%icp) * x%pdot**2))
    if (nrm > 0.0_dp) then
       x%udot = x%udot / nrm
       x%pdot = x%pdot / nrm
    end if
  end subroutine normalise

  subroutine flip(x)
    type(point_t), intent(inout) :: x
    x%udot = -x%udot
    x%pdot = -x%pdot
  end subroutine flip

  subroutine copy_point(a, b)
    type(point_t), intent(in) :: a
    type(point_t), intent(inout) :: b
    b%u = a%u; b%par = a%par; b%udot = a%udot; b%pdot = a%pdot
    if (allocated(a%eig)) b%eig = a%eig
    b%nfound = a%nfound
    b%verdict = a%verdict; b%nright = a%nright
  end subroutine copy_point

  subroutine move_point(a, b)
    type(point_t), intent(inout) :: a, b
    call move_alloc(a%u, b%u); call move_alloc(a%par, b%par)
    call move_alloc(a%udot, b%udot); call move_alloc(a%pdot, b%pdot)
    if (allocated(a%eig)) call move_alloc(a%eig, b%eig)
    b%nfound = a%nfound
    b%verdict = a%verdict; b%nright = a%nright
  end subroutine move_point

  ! x's eigenvalues, the one spectrum every stability statement and spectral
  ! event of a run reads. Equilibria (IPS=1): all NDIM eigenvalues of F_u
  ! (LAPACK dgeev). A BVP with NEIG > 0: the NEIG nearest 0 of the declared
  ! linearisation collocated on the run's mesh (spectrum.f90), Newton-refined;
  ! a shift that is an eigenvalue is replaced by the next of spectrum_shifts.
  ! A failure leaves nfound = -1 (stability unknown, no spectral event
  ! there) and is counted in the record.
  subroutine point_spectrum(ws, prob, st, x)
    type(workspace_t), intent(inout) :: ws
    type(problem_t), intent(in) :: prob
    type(settings_t), intent(in) :: st
    type(point_t), intent(inout) :: x
    type(pencil_t) :: pen
    type(eigen_result_t) :: res
    type(stability_check_t) :: chk
    integer :: status, k
    character(len=512) :: message
    x%nfound = -1
    x%verdict = verdict_undecided
    x%nright = 0
    if (prob%algebraic) then
       call jacobian_eigenvalues(ws, prob, x)
       if (x%nfound > 0) then   ! all eigenvalues: the verdict is exact
          x%nright = count_unstable(x%eig(1:x%nfound))
          x%verdict = merge(verdict_unstable, verdict_stable, x%nright > 0)
       end if
       return
    end if
    if (ws%periodic) then
       ! ISP = 0: no multipliers, no stability (AUTO's); an extended
       ! system's (nphase < ndim) are no orbit's
       if (st%isp /= 0 .and. prob%nphase == prob%ndim) call orbit_multipliers(ws, prob, st, x)
       return
    end if
    if (ws%neig <= 0) return
    message = ''
    call assemble_pencil(ws%lp, st%ntst, st%ncol, ws%col%t, x%u, x%par(1:ws%lp%npar), pen, status, message)
    if (status == spec_ok) then
       do k = 1, size(spectrum_shifts)
          res = eigen_result_t()
          call eigs_shift_invert(pen, min(ws%neig, pen%n * pen%degree), spectrum_shifts(k), .false., &
               spectrum_tol, .true., res)
          status = res%status
          message = res%message
          if (status /= spec_singular) exit
       end do
    end if
    if (status /= spec_ok) then
       ws%nspecfail = ws%nspecfail + 1
       if (ws%nspecfail == 1) ws%specwhy = message
       return
    end if
    x%eig = res%lambda(1:res%nfound)
    x%nfound = res%nfound
    call check_rightmost(pen, spectrum_shifts(k), res, stab_rtol, chk)
    x%verdict = chk%verdict
    x%nright = chk%nright
  end subroutine point_spectrum

  ! The Floquet multipliers of a periodic orbit x (floquet.f90), from the
  ! collocation Jacobian at x; x%nfound = -1 if they cannot be computed.
  subroutine orbit_multipliers(ws, prob, st, x)
    type(workspace_t), intent(inout) :: ws
    type(problem_t), intent(in) :: prob
    type(settings_t), intent(in) :: st
    type(point_t), intent(inout) :: x
    complex(dp) :: mu(prob%ndim)
    integer :: info, i
    if (.not. allocated(ws%floquet_basis)) then
       allocate(ws%floquet_basis(prob%ndim, prob%ndim))
       ws%floquet_basis = 0.0_dp
       do i = 1, prob%ndim
          ws%floquet_basis(i, i) = 1.0_dp
       end do
    end if
    call floquet_multipliers(ws%col, prob, x%u, x%par, st%icp, mu, info, ws%floquet_basis)
    if (info /= 0 .or. .not. all(ieee_is_finite(real(mu))) .or. .not. all(ieee_is_finite(aimag(mu)))) then
       deallocate(ws%floquet_basis)
       ws%nspecfail = ws%nspecfail + 1
       if (ws%nspecfail == 1) then
          if (info > 0) then
             write (ws%specwhy, '(a,i0)') 'the Floquet multipliers: singular collocation block on interval ', info
          else
             ws%specwhy = 'the Floquet multipliers: not finite, or dgeev failed'
          end if
       end if
       return
    end if
    x%eig = mu
    x%nfound = prob%ndim
    ! all multipliers: the verdict is exact
    x%nright = unstable_multipliers(mu)
    x%verdict = merge(verdict_unstable, verdict_stable, x%nright > 0)
  end subroutine orbit_multipliers

  ! The eigenvalues of F_u at an equilibrium x (LAPACK dgeev of the
  ! problem's Jacobian at u(0)); x%nfound = -1 if F_u is not finite or
  ! dgeev fails.
  subroutine jacobian_eigenvalues(ws, prob, x)
    type(workspace_t), intent(inout) :: ws
    type(problem_t), intent(in) :: prob
    type(point_t), intent(inout) :: x
    real(dp) :: f(prob%ndim), a(prob%ndim, prob%ndim), dfdp(prob%ndim, prob%npar)
    real(dp) :: wr(prob%ndim), wi(prob%ndim), vdum(1, 1), work(4 * prob%ndim)
    integer :: info
    f = 0.0_dp; a = 0.0_dp; dfdp = 0.0_dp
    call prob%func(prob%ndim, x%u(:, 1), prob%npar, x%par, 1, f, a, dfdp)
    info = 1
    if (all(ieee_is_finite(a))) &
         call dgeev('N', 'N', prob%ndim, a, prob%ndim, wr, wi, vdum, 1, vdum, 1, work, size(work), info)
    if (info /= 0) then
       ws%nspecfail = ws%nspecfail + 1
       if (ws%nspecfail == 1) then
          ws%specwhy = 'the eigenvalues of F_u: F_u is not finite'
          if (all(ieee_is_finite(a))) write (ws%specwhy, '(a,i0)') 'the eigenvalues of F_u: dgeev info = ', info
       end if
       return
    end if
    x%eig = cmplx(wr, wi, dp)
    x%nfound = prob%ndim
  end subroutine jacobian_eigenvalues

  ! ------------------------------------------------------------ test functions

  ! The tests of the event table at x. The BP test (the determinant of the
  ! bordered Jacobian) and the LP test (dPAR(ICP(1))/ds) use the current
  ! factorisation and the tangent at x.
  ! The spectral tests read x's eigenvalues (point_spectrum); clamp
  ! (default): values within the stability tolerance have no sign.
  subroutine evaluate_tests(ws, st, x, tau, clamp)
    type(workspace_t), intent(in) :: ws
    type(settings_t), intent(in) :: st
    type(point_t), intent(in) :: x
    type(test_value), intent(out) :: tau(:)
    logical, intent(in), optional :: clamp
    type(test_point_t) :: at
    logical :: cl
    cl = .true.
    if (present(clamp)) cl = clamp
    at%pdot1 = x%pdot(1)
    at%det_sign = real(ws%sys%det_sign, dp)
    at%log_det = ws%sys%log_det
    at%l2norm = l2norm(x%u, ws%col%wnode)
    call spectral_values(ws, x, cl, at%spec, at%spec_defined)
    call events_evaluate(ws%events, x%par, at, tau)
  end subroutine evaluate_tests

  ! The spectral test values at x (events.f90 test_point_t%spec): its
  ! eigenvalues' (HB, HH, eigenvalue BP) or a periodic orbit's multipliers'
  ! (PD, TR); none defined where x has no spectrum.
  subroutine spectral_values(ws, x, clamp, value, defined)
    type(workspace_t), intent(in) :: ws
    type(point_t), intent(in) :: x
    logical, intent(in) :: clamp
    real(dp), intent(out) :: value(nspectral)
    logical, intent(out) :: defined(nspectral)
    value = 0.0_dp
    defined = .false.
    if (x%nfound <= 0) return
    if (ws%periodic) then
       call multiplier_tests(x%eig(1:x%nfound), clamp, value(4:5), defined(4:5))
    else
       call spectrum_tests(x%eig(1:x%nfound), clamp, value(1:3), defined(1:3))
    end if
  end subroutine spectral_values

  ! How many of x's eigenvalues (multipliers) are unstable (x has them).
  integer function unstable_count(ws, x)
    type(workspace_t), intent(in) :: ws
    type(point_t), intent(in) :: x
    if (ws%periodic) then
       unstable_count = unstable_multipliers(x%eig(1:x%nfound))
    else
       unstable_count = count_unstable(x%eig(1:x%nfound))
    end if
  end function unstable_count

  ! The first event between x and xnew. A spectral test changes sign at a
  ! real event only if the number of unstable eigenvalues changes too: its
  ! sign change with that number the same is the test switching to another
  ! eigenvalue (two at the same distance from the axis), not an event.
  integer function detect(ws, tau, taunew, x, xnew)
    type(workspace_t), intent(in) :: ws
    type(test_value), intent(in) :: tau(:), taunew(:)
    type(point_t), intent(in) :: x, xnew
    type(test_value) :: seen(size(taunew))
    seen = taunew
    if (x%nfound > 0 .and. xnew%nfound > 0) then
       if (unstable_count(ws, x) == unstable_count(ws, xnew)) then
          where (spectral(ws%events)) seen%sgn = tau%sgn
       end if
    end if
    detect = first_event(tau, seen)
  end function detect

  subroutine locate_value(ws, prob, st, x, ds, tau_a, tau_b, k, target, xs, ok)
    type(workspace_t), intent(inout) :: ws
    type(problem_t), intent(in) :: prob
    type(settings_t), intent(in) :: st
    type(point_t), intent(in) :: x
    real(dp), intent(in) :: ds, target
    type(test_value), intent(in) :: tau_a, tau_b
    integer, intent(in) :: k
    type(point_t), intent(inout) :: xs
    logical, intent(out) :: ok
    real(dp) :: s
    integer :: nit
    character(len=256) :: why
    s = ds / (1.0_dp - ratio(tau_b, tau_a))
    call copy_point(x, xs)
    xs%u = x%u + s * x%udot
    xs%par(st%icp) = x%par(st%icp) + s * x%pdot
    xs%par(st%icp(k)) = target
    call set_parameter_row(ws, st, xs, k)
    call newton(ws, prob, st, xs, nit, ok, why)
    if (ok) call point_spectrum(ws, prob, st, xs)
  end subroutine locate_value

  ! Locate the zero of test ev between x (arclength 0) and arclength ds by
  ! the Illinois variant of regula falsi, each trial a corrected point.
  ! info: 0 located (bracket within tolerance, or an exact zero); 1 the
  ! iterations ran out with every trial converged (xs the last trial, in the
  ! bracket: taken as located, as a looser location); 2 a trial did not
  ! converge (why says why; xs is then not a point of the branch); 3 a
  ! spectral test that jumps there, not an event. own_a: tau_a0 is the
  ! test's value at x (not a stand-in for its sign).
  subroutine locate(ws, prob, st, ev, x, ds, tau_a0, tau_b0, own_a, xs, info, why)
    type(workspace_t), intent(inout) :: ws
    type(problem_t), intent(in) :: prob
    type(settings_t), intent(in) :: st
    integer, intent(in) :: ev
    type(point_t), intent(in) :: x
    real(dp), intent(in) :: ds
    type(test_value), intent(in) :: tau_a0, tau_b0
    logical, intent(in) :: own_a
    type(point_t), intent(inout) :: xs
    integer, intent(out) :: info
    character(len=*), intent(out) :: why
    type(test_value) :: ta, tb, tt
    type(test_value), allocatable :: all(:)
    real(dp) :: sa, sb, s, slast, tol, spec_value(nspectral), last_spec, dlast, llast, z
    ! The determinant test: the bracket's ends and the end last replaced,
    ! (arclength, log|det|) as evaluated (Illinois scales ta, tb), and
    ! whether each is a value of the determinant there. From a BP just
    ! located (not own_a) the determinant also vanishes at x: log|s| is
    ! taken off, so that the model's form fits again.
    real(dp) :: pa(2), pb(2), pc(2), w0
    logical :: pa_own, pb_own, pc_own
    integer :: it, side, nit
    logical :: ok, spec_defined(nspectral), det_model, modelled, progress, short
    allocate(all(ws%nevents))
    short = .false.
    why = ''
    ok = .true.
    last_spec = 0.0_dp
    sa = 0.0_dp; sb = ds; ta = tau_a0; tb = tau_b0
    slast = sb
    dlast = huge(1.0_dp)
    llast = tb%logabs
    side = 0
    tol = ws%events(ev)%rtol * abs(ds)
    info = 1
    det_model = ws%events(ev)%test == test_det
    w0 = merge(0.0_dp, 1.0_dp, own_a)
    pa = [sa, ta%logabs]
    pb = [sb, tb%logabs - w0 * log(abs(sb))]
    pc = 0.0_dp
    pa_own = own_a
    pb_own = .true.
    pc_own = .false.
    progress = .true.
    do it = 1, max(st%itmx, 1) + 20
       s = sa + (sb - sa) / (1.0_dp - ratio(tb, ta))
       ! With three values of the determinant, the zero of the model
       ! c (s - s*) exp(b s) through them (its large factor, the other
       ! eigenvalues, grows exponentially along a step, which slows regula
       ! falsi down): superlinear, in the bracket by construction.
       ! Regula falsi again after a model step that did not halve the move.
       modelled = det_model .and. pa_own .and. pb_own .and. pc_own .and. progress
       if (modelled) then
          call det_model_zero(pa, pb, pc, z, modelled)
          if (modelled) s = z
       end if
       call copy_point(x, xs)
       xs%u = x%u + s * x%udot
       xs%par(st%icp) = x%par(st%icp) + s * x%pdot
       call set_arclength_row(ws, st, x, s)
       call newton(ws, prob, st, xs, nit, ok, why, refactor=.true., &
            near_singular=singular_at_zero(ws%events(ev)))
       if (.not. ok) then
          info = 2
          exit
       end if
       call tangent(ws, xs)
       call normalise(ws, st, xs)
       call point_spectrum(ws, prob, st, xs)
       if (spectral(ws%events(ev))) then
          ! The trial's own spectrum, its test unclamped; no spectrum, or
          ! no eigenvalue the test reads: not located.
          if (xs%nfound <= 0) then
             why = 'the spectrum failed at a trial point: '//trim(ws%specwhy)
             info = 2
             exit
          end if
          ! fewer than at x: values rejected as spurious (spectrum.f90)
          if (xs%nfound < x%nfound) short = .true.
          call spectral_values(ws, xs, .false., spec_value, spec_defined)
          if (.not. spec_defined(ws%events(ev)%test - 4)) then
             why = 'no eigenvalue for the test at a trial point (an eigenvalue left the NEIG computed)'
             info = 2
             exit
          end if
       end if
       call evaluate_tests(ws, st, xs, all, clamp=.false.)
       tt = all(ev)
       if (spectral(ws%events(ev))) last_spec = abs(spec_value(ws%events(ev)%test - 4))
       if (tt%sgn == 0.0_dp) then
          info = 0
          exit
       end if
       if (tt%sgn == ta%sgn) then
          sa = s; ta = tt
          if (side == -1) tb%logabs = tb%logabs - log(2.0_dp)
          side = -1
          pc = pa
          pc_own = pa_own
          pa = [s, tt%logabs - w0 * log(abs(s))]
          pa_own = .true.
       else
          sb = s; tb = tt
          if (side == 1) ta%logabs = ta%logabs - log(2.0_dp)
          side = 1
          pc = pb
          pc_own = pb_own
          pb = [s, tt%logabs - w0 * log(abs(s))]
          pb_own = .true.
       end if
       ! Converged when the bracket is within tolerance (Illinois moves
       ! both ends), or the iterate stalls far below it; a model step
       ! converging superlinearly errs by much less than its last move.
       if (abs(sb - sa) <= tol .or. abs(s - slast) <= 1.0e-3_dp * tol) then
          info = 0
          exit
       end if
       ! (and the determinant fell by 10x or more: nearer its zero)
       if (modelled .and. abs(s - slast) <= tol .and. abs(s - slast) <= 0.1_dp * dlast &
            .and. tt%logabs <= llast - log(10.0_dp)) then
          info = 0
          exit
       end if
       progress = .not. modelled .or. abs(s - slast) <= 0.5_dp * dlast
       dlast = abs(s - slast)
       slast = s
       llast = tt%logabs
    end do
    ! A spectral test is continuous only while the eigenvalue it reads keeps
    ! its identity; where that changes (two eigenvalues trade places) the
    ! sign changes with a jump, and the bracket closes on the jump with the
    ! value far from 0: not an event.
    if (info /= 2 .and. spectral(ws%events(ev))) then
       if (last_spec > 1.0e-2_dp * max(exp(tau_a0%logabs), exp(tau_b0%logabs))) then
          write (why, '(a,es10.3,a)') 'the test function jumps (|value| = ', last_spec, &
               ' where the sign changes: the eigenvalue it reads changed)'
          info = 3
          ! A jump where trials lost eigenvalues may be the event itself
          ! read on another eigenvalue: report it, do not drop it.
          if (short) then
             why = 'the spectrum at a trial point had fewer eigenvalues than at the step''s start '// &
                  '(some rejected as spurious) and the test jumped'
             info = 2
          end if
       end if
    end if
  end subroutine locate

  ! The zero s* in (a(1), b(1)) of f(s) = c (s - s*) exp(beta s) through
  ! three points p = (s, log|f(s)|): a, b the bracket's ends (f of opposite
  ! signs), c outside it on either side. Then log|f| - log|s - s*| is linear
  ! in s; its collinearity residual is monotone in s* between a and b, from
  ! -inf to +inf or back: bisection. Not ok when the residual does not
  ! change sign within the bracket (the model does not fit: data too far
  ! from its form for the log singularities to win in double precision).
  subroutine det_model_zero(a, b, c, z, ok)
    real(dp), intent(in) :: a(2), b(2), c(2)
    real(dp), intent(out) :: z
    logical, intent(out) :: ok
    real(dp) :: lo, hi, sign_lo, margin
    integer :: k
    lo = min(a(1), b(1))
    hi = max(a(1), b(1))
    ! next to the end at lo its own term, -log|s - lo|, dominates
    if (lo == a(1)) then
       sign_lo = sign(1.0_dp, b(1) - c(1))
    else
       sign_lo = sign(1.0_dp, c(1) - a(1))
    end if
    margin = 1.0e-14_dp * (hi - lo)
    z = 0.5_dp * (lo + hi)
    ok = residual(lo + margin) * sign_lo > 0.0_dp .and. residual(hi - margin) * sign_lo < 0.0_dp
    if (.not. ok) return
    do k = 1, 200
       z = 0.5_dp * (lo + hi)
       if (z <= lo .or. z >= hi) exit
       if (residual(z) * sign_lo > 0.0_dp) then
          lo = z
       else
          hi = z
       end if
    end do
  contains
    real(dp) function residual(sz)
      real(dp), intent(in) :: sz
      residual = (a(2) - log(abs(a(1) - sz))) * (b(1) - c(1)) &
           + (b(2) - log(abs(b(1) - sz))) * (c(1) - a(1)) &
           + (c(2) - log(abs(c(1) - sz))) * (a(1) - b(1))
    end function residual
  end subroutine det_model_zero

  ! ------------------------------------------------------------ branch switching

  ! At a branch point the bordered Jacobian [G_X; Xdot_old] is singular; its
  ! null vector is the direction of the other branch (orthogonal to the old).
  subroutine switch_direction(ws, prob, st, x, ok, why)
    type(workspace_t), intent(inout) :: ws
    type(problem_t), intent(in) :: prob
    type(settings_t), intent(in) :: st
    type(point_t), intent(inout) :: x
    logical, intent(out) :: ok
    character(len=*), intent(out) :: why
    integer :: info, i, j, loc(2)
    real(dp) :: nrm, overlap
    type(point_t) :: old
    ok = .false.
    why = ''
    call normalise(ws, st, x)
    call copy_point(x, old)
    call set_arclength_row(ws, st, x, 0.0_dp)
    call evaluate_system(ws, prob, st, x, .true., info)
    if (info /= 0 .and. info /= -1) then
       why = 'could not factor the Jacobian at the branch point'
       return
    end if
    if (info == -1) then
       ! Singular in floating point: its null vector from the factors.
       call abd_null_vector(ws%sys, x%udot, x%pdot)
    else
       ! Inverse iteration from a fixed pseudo-random right-hand side.
       do j = 1, size(ws%r_coll, 2)
          do i = 1, size(ws%r_coll, 1)
             ws%r_coll(i, j) = 1.0_dp + 0.5_dp * sin(real(i + 7 * j, dp))
          end do
       end do
       do i = 1, size(ws%r_bc)
          ws%r_bc(i) = 1.0_dp + 0.5_dp * cos(real(3 * i, dp))
       end do
       ws%r_dense = 0.0_dp
       call abd_solve(ws%sys, ws%r_coll, ws%r_bc, ws%r_dense, x%udot, x%pdot)
    end if
    ! Remove any component along the old tangent, then normalise.
    overlap = inner(ws, st, x, old)
    x%udot = x%udot - overlap * old%udot
    x%pdot = x%pdot - overlap * old%pdot
    call normalise(ws, st, x)
    nrm = inner(ws, st, x, x)
    if (.not. (nrm > 0.5_dp)) then
       why = 'no second null vector'
       return
    end if
    ! Orientation: the largest component at s = 0 positive (a rule over all
    ! nodes ties for symmetric modes, and roundoff would pick); DS picks the side.
    loc(1) = maxloc(abs(x%udot(:, 1)), dim=1)
    loc(2) = 1
    if (abs(x%udot(loc(1), 1)) < 1.0e-8_dp * maxval(abs(x%udot))) loc = maxloc(abs(x%udot))
    if (x%udot(loc(1), loc(2)) < 0.0_dp) call flip(x)
    ok = .true.
  end subroutine switch_direction

  real(dp) function inner(ws, st, a, b)
    type(workspace_t), intent(in) :: ws
    type(settings_t), intent(in) :: st
    type(point_t), intent(in) :: a, b
    integer :: i
    inner = sum(st%thl(st%icp) * a%pdot * b%pdot)
    do i = 1, ws%col%nnodes
       inner = inner + ws%col%wnode(i) * sum(st%thu * a%udot(:, i) * b%udot(:, i))
    end do
  end function inner

  ! ------------------------------------------------------------ step and mesh

  real(dp) function adapted_step(st, ds, nit)
    type(settings_t), intent(in) :: st
    real(dp), intent(in) :: ds
    integer, intent(in) :: nit
    real(dp) :: factor
    ! Few iterations: the predictor was good, lengthen the step; close to
    ! ITNW: shorten it before Newton starts failing.
    if (nit <= 1) then
       factor = 2.0_dp
    else if (nit <= max(2, st%itnw / 2)) then
       factor = 1.5_dp
    else if (nit >= st%itnw - 1 .and. st%itnw > 3) then
       factor = 0.5_dp
    else
       factor = 1.0_dp
    end if
    adapted_step = sign(min(abs(ds) * factor, st%dsmax * (1.0_dp + 1.0e-7_dp)), ds)
    adapted_step = sign(max(abs(adapted_step), st%dsmin), ds)
  end function adapted_step

  ! New mesh equidistributing the error estimate; the BP reference value is
  ! recomputed on it, since determinants on different meshes do not compare.
  subroutine adapt(ws, prob, st, x, tau)
    type(workspace_t), intent(inout) :: ws
    type(problem_t), intent(in) :: prob
    type(settings_t), intent(in) :: st
    type(point_t), intent(inout) :: x
    type(test_value), intent(inout) :: tau(:)
    real(dp), allocatable :: t(:), t_old(:)
    type(test_value), allocatable :: fresh(:)
    type(point_t) :: x_old
    integer :: status
    logical :: ok
    character(len=256) :: why
    t = ws%col%t
    t_old = ws%col%t
    call copy_point(x, x_old)
    call adapt_and_interpolate(prob%ndim, st%ntst, st%ncol, t, x%u, x%udot, status)
    if (status /= 0) then
       call copy_point(x_old, x)
       return
    end if
    if (all(t == ws%col%t)) return
    call collocation_set_mesh(ws%col, t)
    call normalise(ws, st, x)
    if (ws%periodic) call phase_from_orbit(prob, x%u, x%par, ws%phase)
    if (any(mesh_dependent(ws%events))) then
       allocate(fresh(size(tau)))
       call set_arclength_row(ws, st, x, 0.0_dp)
       call refactor(ws, prob, st, x, ok, why)
       if (.not. ok) then
          ! No reference value on the new mesh: keep the old mesh.
          call collocation_set_mesh(ws%col, t_old)
          call copy_point(x_old, x)
          return
       end if
       call evaluate_tests(ws, st, x, fresh)
       where (mesh_dependent(ws%events)) tau = fresh
    end if
  end subroutine adapt

  ! ------------------------------------------------------------ output

  ! One point into the record (labelled and stored with keep_solution).
  subroutine record(ws, rec, x, pt, ty, lab, nit, ds, keep_solution)
    type(workspace_t), intent(in) :: ws
    type(branch_record_t), intent(inout) :: rec
    type(point_t), intent(in) :: x
    integer, intent(in) :: pt, ty, nit
    integer, intent(inout) :: lab
    real(dp), intent(in) :: ds
    logical, intent(in) :: keep_solution
    integer :: nunstable
    complex(dp) :: eig(ws%neig)
    nunstable = -1
    eig = (0.0_dp, 0.0_dp)
    if (x%nfound > 0) then
       eig(1:x%nfound) = x%eig(1:x%nfound)
       ! Stable only as the rightmost check decides; unstable ones it found
       ! beyond eig count too; undecided is unknown (-1).
       select case (x%verdict)
       case (verdict_unstable)
          nunstable = max(unstable_count(ws, x), x%nright)
       case (verdict_stable)
          nunstable = 0
       end select
    end if
    call record_point(rec, x%u, x%par, x%udot, x%pdot, ws%col%t, ws%col%wnode, pt, ty, lab, nit, &
         ds, keep_solution, eig, x%nfound, nunstable)
    ! AUTO's sign of PT: negative at a stable point (no eigenvalue with
    ! Re lam beyond the tolerance, events.f90 count_unstable); a stored
    ! solution keeps PT positive, as in AUTO's s-file.
    if (nunstable == 0) rec%pt(rec%npoints) = -pt
  end subroutine record

end module continuation
