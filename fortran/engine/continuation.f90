! Pseudo-arclength continuation of BVP solutions: Newton/Newton-chord on the
! bordered collocation system, step control, detection and location of folds
! (LP), branch points (BP), user values (UZ) and bounds, branch switching.
module continuation
  use coathanger_kinds, only: dp
  use problem_interface, only: problem_t
  use abd_solver, only: abd_system, abd_allocate, abd_factor, abd_solve
  use collocation, only: collocation_t, collocation_setup, collocation_set_mesh, &
       collocation_evaluate, node_block
  use mesh, only: adapt_and_interpolate, interpolate_solution, uniform_mesh
  use, intrinsic :: ieee_arithmetic, only: ieee_is_nan
  implicit none
  private

  ! AUTO-07p type codes for BVPs.
  integer, parameter, public :: ty_regular = 0, ty_labelled = 4, ty_lp = 5, ty_bp = 6, &
       ty_uz = -4, ty_ep = 9, ty_mx = -9
  integer, parameter, public :: status_ok = 0, status_mx = 1, status_nan = 2, &
       status_input = 3, status_singular = 4
  ! Start modes.
  integer, parameter, public :: start_fresh = 0, start_with_tangent = 1, start_switch = 2, &
       start_fresh_restart = 3

  type, public :: settings_t
     integer :: ntst = 10, ncol = 4, iad = 3, isp = 2, ilp = 1, nmx = 100, npr = 0
     integer :: itnw = 5, nwtn = 3, iads = 1, itmx = 8, stop_bp = 0, stop_lp = 0
     real(dp) :: ds = 0.01_dp, dsmin = 1.0e-5_dp, dsmax = 0.1_dp
     real(dp) :: epsl = 1.0e-7_dp, epsu = 1.0e-7_dp, epss = 1.0e-5_dp
     real(dp) :: rl0 = -huge(1.0_dp), rl1 = huge(1.0_dp), a0 = -huge(1.0_dp), a1 = huge(1.0_dp)
     integer, allocatable :: icp(:)
     real(dp), allocatable :: thl(:), thu(:)
     integer, allocatable :: uzr_index(:), uzr_stop(:)
     real(dp), allocatable :: uzr_value(:)
  end type settings_t

  type, public :: branch_record_t
     integer :: npoints = 0
     integer, allocatable :: pt(:), ty(:), lab(:), nit(:)
     real(dp), allocatable :: par(:,:), l2norm(:), step(:)
     real(dp), allocatable :: umax(:,:), umin(:,:), ustart(:,:), uend(:,:)
     integer :: nsol = 0
     integer, allocatable :: sol_lab(:), sol_ty(:), sol_pt(:)
     real(dp), allocatable :: sol_t(:,:), sol_u(:,:,:), sol_par(:,:), sol_udot(:,:,:), sol_pardot(:,:)
     integer :: status = status_ok
     character(len=512) :: message = ''
     integer :: nsteps = 0, nnewton = 0, nfactor = 0
  end type branch_record_t

  ! A point on the branch with its unit tangent.
  type :: point_t
     real(dp), allocatable :: u(:,:), par(:), udot(:,:), pdot(:)
  end type point_t

  ! A test function value kept as sign and log magnitude (determinants overflow).
  type :: test_value
     real(dp) :: sgn = 0.0_dp, logabs = 0.0_dp
  end type test_value

  type :: workspace_t
     type(collocation_t) :: col
     type(abd_system) :: sys
     real(dp), allocatable :: r_coll(:,:), r_bc(:), r_dense(:), dx(:,:), dxp(:)
     real(dp), allocatable :: cu(:,:), cp(:)
     real(dp) :: beta = 0.0_dp
     integer :: nfpar = 0, ndense = 0, nevents = 0
     integer :: ev_lp = 0, ev_bp = 0, ev_uz0 = 0, ev_rl0 = 0, ev_rl1 = 0, ev_a0 = 0, ev_a1 = 0
     integer :: nnewton = 0, nfactor = 0
  end type workspace_t

  public :: run_branch

contains

  ! ---------------------------------------------------------------- driver

  subroutine run_branch(prob, st, mode, ntst0, ncol0, t0, u0, par0, udot0, pdot0, label0, rec)
    type(problem_t), intent(in) :: prob
    type(settings_t), intent(in) :: st
    integer, intent(in) :: mode, ntst0, ncol0, label0
    real(dp), intent(in) :: t0(:), u0(:,:), par0(:), udot0(:,:), pdot0(:)
    type(branch_record_t), intent(inout) :: rec
    type(workspace_t) :: ws
    type(point_t) :: x, xnew, xstar
    type(test_value), allocatable :: tau(:), taunew(:), taustar(:)
    real(dp) :: ds
    integer :: lab, pt, nit, ev, nbp, nlp, steps_since_adapt, info, istep, sty
    logical :: ok, stop_now, pinned, confirm
    type(point_t) :: xa
    type(test_value), allocatable :: told(:)
    integer :: last_event
    integer :: kpin
    real(dp) :: target
    character(len=256) :: why

    call check_settings(prob, st, ntst0, ncol0, rec)
    if (rec%status /= status_ok) return
    call workspace_setup(ws, prob, st)
    call start_point(ws, prob, st, ntst0, ncol0, t0, u0, par0, udot0, pdot0, x)
    lab = label0
    pt = 1
    nbp = 0; nlp = 0
    ! As AUTO-07p: a hair longer than asked, so that steps of round size do not
    ! land exactly on a branch point of round parameter value.
    ds = st%ds
    allocate(tau(ws%nevents), taunew(ws%nevents), taustar(ws%nevents), told(ws%nevents))
    last_event = 0

    select case (mode)
    case (start_fresh, start_fresh_restart)
       call set_parameter_row(ws, st, x, 1)
       call newton(ws, prob, st, x, nit, ok, why, refactor=.true.)
       if (.not. ok) then
          call fail(rec, status_mx, 'starting solution did not converge: '//trim(why))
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
          call fail(rec, status_mx, 'restart solution did not converge: '//trim(why))
          return
       end if
       call tangent(ws, x)
    case (start_switch)
       call switch_direction(ws, prob, st, x, ok, why)
       if (.not. ok) then
          call fail(rec, status_singular, 'branch switching failed: '//trim(why))
          return
       end if
    case default
       call fail(rec, status_input, 'unknown start mode')
       return
    end select
    call normalise(ws, st, x)
    ! Reference test values with the continuation row the steps will use.
    call set_arclength_row(ws, st, x, 0.0_dp)
    call evaluate_system(ws, prob, st, x, .true., info)
    call evaluate_tests(ws, st, x, tau)
    ! As in AUTO-07p: a fresh start is EP with the first label; a restart's
    ! first point repeats a stored solution and is not labelled again.
    if (mode == start_fresh) then
       call record_point(ws, prob, rec, x, pt, ty_ep, lab, 0, 0.0_dp, .true.)
    else
       call record_point(ws, prob, rec, x, pt, ty_regular, lab, 0, 0.0_dp, .false.)
    end if

    steps_since_adapt = 0
    istep = 0
    do
       if (pt >= st%nmx) then
          call retype_last(ws, rec, x, ty_ep, lab)
          exit
       end if
       ! Predictor-corrector step, halving the step on failure.
       do
          call copy_point(x, xnew)
          xnew%u = x%u + ds * x%udot
          xnew%par(st%icp) = x%par(st%icp) + ds * x%pdot
          call set_arclength_row(ws, st, x, ds)
          call newton(ws, prob, st, xnew, nit, ok, why)
          if (ok) exit
          ds = 0.5_dp * ds
          if (abs(ds) < st%dsmin) then
             pt = pt + 1
             call record_point(ws, prob, rec, x, pt, ty_mx, lab, nit, ds, .true.)
             write (rec%message, '(a,i0,a,es12.5,a)') 'no convergence at point ', pt, &
                  ' (PAR(ICP(1)) = ', x%par(st%icp(1)), ') with the step at DSMIN: '//trim(why)
             rec%status = status_mx
             call finish(ws, rec)
             return
          end if
       end do
       istep = istep + 1
       call tangent(ws, xnew)
       call normalise(ws, st, xnew)
       call evaluate_tests(ws, st, xnew, taunew)
       ev = first_event(ws, tau, taunew)
       confirm = .false.
       if (ev /= 0) confirm = event_type(ws, ev) == ty_lp .or. event_type(ws, ev) == ty_bp
       if (confirm) then
          ! The step's LP and BP tests came from the factorisation Newton last made (at
          ! the predictor with NWTN = 1): confirm the crossing with both ends
          ! refactored at their converged points, the function locate uses.
          told = tau
          call set_arclength_row(ws, st, x, 0.0_dp)
          call evaluate_system(ws, prob, st, x, .true., info)
          call copy_point(x, xa)
          call tangent(ws, xa)
          call normalise(ws, st, xa)
          call evaluate_tests(ws, st, xa, tau)
          ! A point just located keeps the side its event was passed to.
          if (last_event > 0) tau(last_event) = told(last_event)
          call set_arclength_row(ws, st, x, ds)
          call evaluate_system(ws, prob, st, xnew, .true., info)
          call tangent(ws, xnew)
          call normalise(ws, st, xnew)
          call evaluate_tests(ws, st, xnew, taunew)
          ev = first_event(ws, tau, taunew)
       end if
       last_event = 0

       stop_now = .false.
       if (ev == 0) then
          call move_point(xnew, x)
          tau = taunew
          pt = pt + 1
          sty = ty_regular
          if (st%npr > 0) then
             if (mod(pt, st%npr) == 0) sty = ty_labelled
          end if
          call record_point(ws, prob, rec, x, pt, sty, lab, nit, ds, sty /= ty_regular)
       else
          pinned = pinned_parameter(ws, st, ev, kpin, target)
          if (pinned) call locate_value(ws, prob, st, x, ds, tau(ev), taunew(ev), kpin, target, &
               xstar, pinned)
          if (.not. pinned) call locate(ws, prob, st, ev, x, ds, tau(ev), taunew(ev), xstar, info)
          ! At a BP the bordered system is singular, and a pinned parameter
          ! row says nothing about the tangent: keep the old tangent.
          if (ev == ws%ev_bp .or. pinned) then
             xstar%udot = x%udot
             xstar%pdot = x%pdot
          end if
          call evaluate_tests(ws, st, xstar, taustar)
          if (pinned) then
             ! That factorisation had the parameter row: BP and LP tests keep
             ! the values of x (no crossing was found before this event).
             if (ws%ev_bp > 0) taustar(ws%ev_bp) = tau(ws%ev_bp)
             if (ws%ev_lp > 0) taustar(ws%ev_lp) = tau(ws%ev_lp)
          end if
          ! The located event counts as crossed.
          taustar(ev) = taunew(ev)
          call move_point(xstar, x)
          tau = taustar
          last_event = ev
          pt = pt + 1
          sty = event_type(ws, ev)
          call record_point(ws, prob, rec, x, pt, sty, lab, nit, ds, .true.)
          if (sty == ty_bp) nbp = nbp + 1
          if (sty == ty_lp) nlp = nlp + 1
          if (st%stop_bp > 0 .and. nbp >= st%stop_bp) stop_now = .true.
          if (st%stop_lp > 0 .and. nlp >= st%stop_lp) stop_now = .true.
          if (ev >= ws%ev_uz0 .and. ev < ws%ev_uz0 + size(st%uzr_index)) then
             if (st%uzr_stop(ev - ws%ev_uz0 + 1) /= 0) stop_now = .true.
          end if
          if (sty == ty_ep) stop_now = .true.
       end if
       if (stop_now) exit

       if (st%iads > 0) then
          if (mod(istep, st%iads) == 0) ds = adapted_step(st, ds, nit)
       end if
       if (st%iad > 0) then
          steps_since_adapt = steps_since_adapt + 1
          ! Not at a located event: its test value is ~0 with either sign.
          if (steps_since_adapt >= st%iad .and. ev == 0) then
             steps_since_adapt = 0
             call adapt(ws, prob, st, x, tau)
          end if
       end if
    end do
    call finish(ws, rec)
  end subroutine run_branch

  subroutine fail(rec, status, message)
    type(branch_record_t), intent(inout) :: rec
    integer, intent(in) :: status
    character(len=*), intent(in) :: message
    rec%status = status
    rec%message = message
  end subroutine fail

  subroutine finish(ws, rec)
    type(workspace_t), intent(in) :: ws
    type(branch_record_t), intent(inout) :: rec
    rec%nnewton = ws%nnewton
    rec%nfactor = ws%nfactor
  end subroutine finish

  subroutine check_settings(prob, st, ntst0, ncol0, rec)
    type(problem_t), intent(in) :: prob
    type(settings_t), intent(in) :: st
    integer, intent(in) :: ntst0, ncol0
    type(branch_record_t), intent(inout) :: rec
    integer :: nfpar
    nfpar = size(st%icp)
    if (st%ncol < 2 .or. st%ncol > 7) then
       call fail(rec, status_input, 'NCOL must be between 2 and 7')
    else if (st%ntst < 1) then
       call fail(rec, status_input, 'NTST must be at least 1')
    else if (ncol0 < 1 .or. ntst0 < 1) then
       call fail(rec, status_input, 'the starting solution has no mesh')
    else if (nfpar /= prob%nbc + prob%nint + 1 - prob%ndim) then
       write (rec%message, '(a,i0,a,i0,a)') 'ICP has ', nfpar, ' free parameters; NBC + NINT - NDIM + 1 = ', &
            prob%nbc + prob%nint + 1 - prob%ndim, ' are needed'
       rec%status = status_input
    else if (any(st%icp < 1) .or. any(st%icp > prob%npar)) then
       call fail(rec, status_input, 'an ICP index is outside 1..NPAR')
    else if (st%ds == 0.0_dp .or. st%dsmin <= 0.0_dp .or. st%dsmax < st%dsmin) then
       call fail(rec, status_input, 'need DS /= 0 and 0 < DSMIN <= DSMAX')
    else if (abs(st%ds) < st%dsmin .or. abs(st%ds) > st%dsmax) then
       call fail(rec, status_input, 'need DSMIN <= |DS| <= DSMAX')
    end if
  end subroutine check_settings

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
    ! Event slots: LP, BP, each UZR value, then the bounds.
    ws%nevents = 0
    if (st%ilp > 0) call add_event(ws%ev_lp)
    ! As AUTO-07p: BVP branch points for |ISP| >= 2 except ISP = 4.
    if (abs(st%isp) >= 2 .and. abs(st%isp) /= 4) call add_event(ws%ev_bp)
    ws%ev_uz0 = ws%nevents + 1
    ws%nevents = ws%nevents + size(st%uzr_index)
    if (st%rl0 > -huge(1.0_dp)) call add_event(ws%ev_rl0)
    if (st%rl1 < huge(1.0_dp)) call add_event(ws%ev_rl1)
    if (st%a0 > -huge(1.0_dp)) call add_event(ws%ev_a0)
    if (st%a1 < huge(1.0_dp)) call add_event(ws%ev_a1)
  contains
    subroutine add_event(slot)
      integer, intent(out) :: slot
      ws%nevents = ws%nevents + 1
      slot = ws%nevents
    end subroutine add_event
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
    integer :: i, kind, j, c, nd
    nd = ws%ndense
    call collocation_evaluate(ws%col, prob, x%u, x%par, st%icp, jacobian, ws%sys, &
         ws%r_coll, ws%r_bc, ws%r_dense)
    ws%r_dense(nd) = sum(ws%cu * x%u) + sum(ws%cp * x%par(st%icp)) - ws%beta
    info = 0
    if (.not. jacobian) return
    ws%sys%dense_mesh(nd, :, :) = 0.0_dp
    do i = 1, ws%col%nnodes
       call node_block(ws%col, i, kind, j, c)
       if (kind == 0) then
          ws%sys%dense_mesh(nd, :, j) = ws%cu(:, i)
       else
          ws%sys%dense_int(nd, c + 1:c + prob%ndim, j) = ws%cu(:, i)
       end if
    end do
    ws%sys%dense_p(nd, :) = ws%cp
    ! A NaN in the matrix surfaces as a NaN determinant or correction.
    call abd_factor(ws%sys, info)
    if (ieee_is_nan(ws%sys%log_det)) info = -2
    ws%nfactor = ws%nfactor + 1
  end subroutine evaluate_system

  logical function residual_has_nan(ws)
    type(workspace_t), intent(in) :: ws
    residual_has_nan = any(ieee_is_nan(ws%r_coll)) .or. any(ieee_is_nan(ws%r_bc)) &
         .or. any(ieee_is_nan(ws%r_dense))
  end function residual_has_nan

  ! Newton (Jacobian updated in the first NWTN iterations, chord after) on the
  ! bordered system; with refactor, the factorisation is that of the converged point.
  subroutine newton(ws, prob, st, x, nit, ok, why, refactor, near_singular)
    type(workspace_t), intent(inout) :: ws
    type(problem_t), intent(in) :: prob
    type(settings_t), intent(in) :: st
    type(point_t), intent(inout) :: x
    integer, intent(out) :: nit
    logical, intent(out) :: ok
    character(len=*), intent(out) :: why
    logical, intent(in), optional :: refactor
    ! Near a branch point Newton converges only linearly: full Newton and
    ! four times ITNW iterations there.
    logical, intent(in), optional :: near_singular
    integer :: it, info, itmax, njac, stalled
    real(dp) :: du, dp_, umax, pmax, best_du
    logical :: jac
    ok = .false.
    why = ''
    nit = 0
    itmax = st%itnw
    njac = max(1, st%nwtn)
    best_du = huge(1.0_dp)
    stalled = 0
    if (present(near_singular)) then
       if (near_singular) then
          itmax = 4 * st%itnw
          njac = itmax
       end if
    end if
    do it = 1, itmax
       jac = it <= njac
       call evaluate_system(ws, prob, st, x, jac, info)
       if (residual_has_nan(ws) .or. info == -2) then
          why = 'NaN in the right-hand side, boundary or integral conditions'
          return
       end if
       if (info /= 0) then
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
       if (du <= st%epsu .and. dp_ <= st%epsl) then
          ! Regular steps reuse the last factorisation (as AUTO does) for
          ! the tangent and the tests; event location refactors here.
          ok = .true.
          if (.not. present(refactor)) return
          if (.not. refactor) return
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
    write (why, '(a,i0,a,es9.2,a,es9.2)') 'Newton did not converge in ', itmax, &
         ' iterations (ITNW); last relative corrections u ', du, ', par ', dp_
  end subroutine newton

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
  end subroutine copy_point

  subroutine move_point(a, b)
    type(point_t), intent(inout) :: a, b
    call move_alloc(a%u, b%u); call move_alloc(a%par, b%par)
    call move_alloc(a%udot, b%udot); call move_alloc(a%pdot, b%pdot)
  end subroutine move_point

  ! ------------------------------------------------------------ test functions

  ! tau(ev) at x. The BP test (the determinant of the bordered Jacobian) and
  ! the LP test (dPAR(ICP(1))/ds) use the factorisation and tangent at x.
  subroutine evaluate_tests(ws, st, x, tau)
    type(workspace_t), intent(in) :: ws
    type(settings_t), intent(in) :: st
    type(point_t), intent(in) :: x
    type(test_value), intent(out) :: tau(:)
    integer :: k
    real(dp) :: l2
    if (ws%ev_lp > 0) tau(ws%ev_lp) = plain(x%pdot(1))
    if (ws%ev_bp > 0) then
       tau(ws%ev_bp)%sgn = real(ws%sys%det_sign, dp)
       tau(ws%ev_bp)%logabs = ws%sys%log_det
       if (ws%sys%log_det <= -huge(1.0_dp)) tau(ws%ev_bp)%sgn = 0.0_dp
    end if
    do k = 1, size(st%uzr_index)
       tau(ws%ev_uz0 + k - 1) = plain(x%par(st%uzr_index(k)) - st%uzr_value(k))
    end do
    if (ws%ev_rl0 > 0) tau(ws%ev_rl0) = plain(x%par(st%icp(1)) - st%rl0)
    if (ws%ev_rl1 > 0) tau(ws%ev_rl1) = plain(st%rl1 - x%par(st%icp(1)))
    if (ws%ev_a0 > 0 .or. ws%ev_a1 > 0) then
       l2 = l2norm(ws, x%u)
       if (ws%ev_a0 > 0) tau(ws%ev_a0) = plain(l2 - st%a0)
       if (ws%ev_a1 > 0) tau(ws%ev_a1) = plain(st%a1 - l2)
    end if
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
  integer function first_event(ws, tau, taunew)
    type(workspace_t), intent(in) :: ws
    type(test_value), intent(in) :: tau(:), taunew(:)
    integer :: e
    real(dp) :: fraction, best
    first_event = 0
    best = 2.0_dp
    do e = 1, ws%nevents
       if (tau(e)%sgn * taunew(e)%sgn < 0.0_dp) then
          fraction = 1.0_dp / (1.0_dp - ratio(taunew(e), tau(e)))
          if (fraction < best) then
             best = fraction
             first_event = e
          end if
       end if
    end do
  end function first_event

  integer function event_type(ws, ev)
    type(workspace_t), intent(in) :: ws
    integer, intent(in) :: ev
    if (ev == ws%ev_lp) then
       event_type = ty_lp
    else if (ev == ws%ev_bp) then
       event_type = ty_bp
    else if (ev == ws%ev_rl0 .or. ev == ws%ev_rl1 .or. ev == ws%ev_a0 .or. ev == ws%ev_a1) then
       event_type = ty_ep
    else
       event_type = ty_uz
    end if
  end function event_type

  ! Is event ev a value of a free parameter (UZR on one, RL0, RL1)? Then it is
  ! located directly: one Newton solve with that parameter pinned.
  logical function pinned_parameter(ws, st, ev, k, target)
    type(workspace_t), intent(in) :: ws
    type(settings_t), intent(in) :: st
    integer, intent(in) :: ev
    integer, intent(out) :: k
    real(dp), intent(out) :: target
    integer :: j, m
    pinned_parameter = .false.
    k = 0
    target = 0.0_dp
    if (ev == ws%ev_rl0 .or. ev == ws%ev_rl1) then
       k = 1
       target = merge(st%rl0, st%rl1, ev == ws%ev_rl0)
       pinned_parameter = .true.
    else if (ev >= ws%ev_uz0 .and. ev < ws%ev_uz0 + size(st%uzr_index)) then
       j = ev - ws%ev_uz0 + 1
       do m = 1, size(st%icp)
          if (st%icp(m) == st%uzr_index(j)) then
             k = m
             target = st%uzr_value(j)
             pinned_parameter = .true.
          end if
       end do
    end if
  end function pinned_parameter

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
  end subroutine locate_value

  ! Locate the zero of test ev between x (arclength 0) and arclength ds by
  ! the Illinois variant of regula falsi, each trial a corrected point.
  subroutine locate(ws, prob, st, ev, x, ds, tau_a0, tau_b0, xs, info)
    type(workspace_t), intent(inout) :: ws
    type(problem_t), intent(in) :: prob
    type(settings_t), intent(in) :: st
    integer, intent(in) :: ev
    type(point_t), intent(in) :: x
    real(dp), intent(in) :: ds
    type(test_value), intent(in) :: tau_a0, tau_b0
    type(point_t), intent(inout) :: xs
    integer, intent(out) :: info
    type(test_value) :: ta, tb, tt
    type(test_value), allocatable :: all(:)
    real(dp) :: sa, sb, s, slast, tol
    integer :: it, side, nit
    logical :: ok
    character(len=256) :: why
    allocate(all(ws%nevents))
    sa = 0.0_dp; sb = ds; ta = tau_a0; tb = tau_b0
    slast = sb
    side = 0
    tol = st%epss * abs(ds)
    if (event_type(ws, ev) /= ty_bp .and. event_type(ws, ev) /= ty_lp) tol = 1.0e-12_dp * abs(ds)
    info = 1
    do it = 1, max(st%itmx, 1) + 20
       s = sa + (sb - sa) / (1.0_dp - ratio(tb, ta))
       call copy_point(x, xs)
       xs%u = x%u + s * x%udot
       xs%par(st%icp) = x%par(st%icp) + s * x%pdot
       call set_arclength_row(ws, st, x, s)
       call newton(ws, prob, st, xs, nit, ok, why, refactor=.true., &
            near_singular=event_type(ws, ev) == ty_bp)
       if (.not. ok) exit
       call tangent(ws, xs)
       call normalise(ws, st, xs)
       call evaluate_tests(ws, st, xs, all)
       tt = all(ev)
       if (tt%sgn == 0.0_dp) then
          info = 0
          exit
       end if
       if (tt%sgn == ta%sgn) then
          sa = s; ta = tt
          if (side == -1) tb%logabs = tb%logabs - log(2.0_dp)
          side = -1
       else
          sb = s; tb = tt
          if (side == 1) ta%logabs = ta%logabs - log(2.0_dp)
          side = 1
       end if
       ! Converged when the bracket is within tolerance (Illinois moves
       ! both ends), or the iterate stalls far below it.
       if (abs(sb - sa) <= tol .or. abs(s - slast) <= 1.0e-3_dp * tol) then
          info = 0
          exit
       end if
       slast = s
    end do
    if (.not. ok) then
       ! Keep the bracket end that converged last.
       call copy_point(x, xs)
       xs%u = x%u + sa * x%udot
       xs%par(st%icp) = x%par(st%icp) + sa * x%pdot
       call set_arclength_row(ws, st, x, sa)
       call newton(ws, prob, st, xs, nit, ok, why, refactor=.true., near_singular=.true.)
       call tangent(ws, xs)
       call normalise(ws, st, xs)
    end if
  end subroutine locate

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
       why = 'the Jacobian at the branch point is exactly singular'
       return
    end if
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
    real(dp), allocatable :: t(:)
    type(test_value), allocatable :: fresh(:)
    integer :: status, info
    t = ws%col%t
    call adapt_and_interpolate(prob%ndim, st%ntst, st%ncol, t, x%u, x%udot, status)
    if (status /= 0) return
    if (all(t == ws%col%t)) return
    call collocation_set_mesh(ws%col, t)
    call normalise(ws, st, x)
    if (ws%ev_bp > 0) then
       allocate(fresh(size(tau)))
       call set_arclength_row(ws, st, x, 0.0_dp)
       call evaluate_system(ws, prob, st, x, .true., info)
       call evaluate_tests(ws, st, x, fresh)
       tau(ws%ev_bp) = fresh(ws%ev_bp)
    end if
  end subroutine adapt

  ! ------------------------------------------------------------ output

  real(dp) function l2norm(ws, u)
    type(workspace_t), intent(in) :: ws
    real(dp), intent(in) :: u(:,:)
    integer :: i
    l2norm = 0.0_dp
    do i = 1, ws%col%nnodes
       l2norm = l2norm + ws%col%wnode(i) * sum(u(:, i)**2)
    end do
    l2norm = sqrt(l2norm)
  end function l2norm

  subroutine record_point(ws, prob, rec, x, pt, ty, lab, nit, ds, keep_solution)
    type(workspace_t), intent(in) :: ws
    type(problem_t), intent(in) :: prob
    type(branch_record_t), intent(inout) :: rec
    type(point_t), intent(in) :: x
    integer, intent(in) :: pt, ty, nit
    integer, intent(inout) :: lab
    real(dp), intent(in) :: ds
    logical, intent(in) :: keep_solution
    integer :: n, label
    call grow_points(rec, prob%ndim, prob%npar)
    rec%npoints = rec%npoints + 1
    n = rec%npoints
    label = 0
    if (keep_solution) then
       lab = lab + 1
       label = lab
    end if
    rec%pt(n) = pt
    rec%ty(n) = ty
    rec%lab(n) = label
    rec%nit(n) = nit
    rec%step(n) = ds
    rec%par(:, n) = x%par
    rec%l2norm(n) = l2norm(ws, x%u)
    rec%umax(:, n) = maxval(x%u, dim=2)
    rec%umin(:, n) = minval(x%u, dim=2)
    rec%ustart(:, n) = x%u(:, 1)
    rec%uend(:, n) = x%u(:, ws%col%nnodes)
    rec%nsteps = pt
    if (keep_solution) call store_solution(ws, rec, x, pt, ty, label)
  end subroutine record_point

  ! The last recorded point becomes an end point (NMX reached).
  subroutine retype_last(ws, rec, x, ty, lab)
    type(workspace_t), intent(in) :: ws
    type(branch_record_t), intent(inout) :: rec
    type(point_t), intent(in) :: x
    integer, intent(in) :: ty
    integer, intent(inout) :: lab
    integer :: n
    n = rec%npoints
    if (rec%ty(n) /= ty_regular .and. rec%ty(n) /= ty_labelled) return
    rec%ty(n) = ty
    if (rec%lab(n) == 0) then
       lab = lab + 1
       rec%lab(n) = lab
       call store_solution(ws, rec, x, rec%pt(n), ty, lab)
    else
       rec%sol_ty(rec%nsol) = ty
    end if
  end subroutine retype_last

  subroutine store_solution(ws, rec, x, pt, ty, label)
    type(workspace_t), intent(in) :: ws
    type(branch_record_t), intent(inout) :: rec
    type(point_t), intent(in) :: x
    integer, intent(in) :: pt, ty, label
    integer :: n
    call grow_solutions(rec, size(x%u, 1), ws%col%nnodes, size(x%par), size(x%pdot), ws%col%ntst)
    rec%nsol = rec%nsol + 1
    n = rec%nsol
    rec%sol_lab(n) = label
    rec%sol_ty(n) = ty
    rec%sol_pt(n) = pt
    rec%sol_t(:, n) = ws%col%t
    rec%sol_u(:, :, n) = x%u
    rec%sol_par(:, n) = x%par
    rec%sol_udot(:, :, n) = x%udot
    rec%sol_pardot(:, n) = x%pdot
  end subroutine store_solution

  subroutine grow_points(rec, ndim, npar)
    type(branch_record_t), intent(inout) :: rec
    integer, intent(in) :: ndim, npar
    integer :: cap, n
    n = rec%npoints
    if (allocated(rec%pt)) then
       if (size(rec%pt) > n) return
       cap = 2 * size(rec%pt)
    else
       cap = 64
    end if
    call grow_i(rec%pt); call grow_i(rec%ty); call grow_i(rec%lab); call grow_i(rec%nit)
    call grow_r1(rec%l2norm); call grow_r1(rec%step)
    call grow_r2(rec%par, npar); call grow_r2(rec%umax, ndim); call grow_r2(rec%umin, ndim)
    call grow_r2(rec%ustart, ndim); call grow_r2(rec%uend, ndim)
  contains
    subroutine grow_i(a)
      integer, allocatable, intent(inout) :: a(:)
      integer, allocatable :: b(:)
      allocate(b(cap)); b = 0
      if (allocated(a)) b(1:n) = a(1:n)
      call move_alloc(b, a)
    end subroutine grow_i
    subroutine grow_r1(a)
      real(dp), allocatable, intent(inout) :: a(:)
      real(dp), allocatable :: b(:)
      allocate(b(cap)); b = 0.0_dp
      if (allocated(a)) b(1:n) = a(1:n)
      call move_alloc(b, a)
    end subroutine grow_r1
    subroutine grow_r2(a, m)
      real(dp), allocatable, intent(inout) :: a(:,:)
      integer, intent(in) :: m
      real(dp), allocatable :: b(:,:)
      allocate(b(m, cap)); b = 0.0_dp
      if (allocated(a)) b(:, 1:n) = a(:, 1:n)
      call move_alloc(b, a)
    end subroutine grow_r2
  end subroutine grow_points

  subroutine grow_solutions(rec, ndim, nnodes, npar, nfpar, ntst)
    type(branch_record_t), intent(inout) :: rec
    integer, intent(in) :: ndim, nnodes, npar, nfpar, ntst
    integer :: cap, n
    integer, allocatable :: bi(:)
    real(dp), allocatable :: b2(:,:), b3(:,:,:)
    n = rec%nsol
    if (allocated(rec%sol_lab)) then
       if (size(rec%sol_lab) > n) return
       cap = 2 * size(rec%sol_lab)
    else
       cap = 8
    end if
    allocate(bi(cap)); bi = 0; if (n > 0) bi(1:n) = rec%sol_lab(1:n); call move_alloc(bi, rec%sol_lab)
    allocate(bi(cap)); bi = 0; if (n > 0) bi(1:n) = rec%sol_ty(1:n); call move_alloc(bi, rec%sol_ty)
    allocate(bi(cap)); bi = 0; if (n > 0) bi(1:n) = rec%sol_pt(1:n); call move_alloc(bi, rec%sol_pt)
    allocate(b2(ntst + 1, cap)); b2 = 0; if (n > 0) b2(:, 1:n) = rec%sol_t(:, 1:n)
    call move_alloc(b2, rec%sol_t)
    allocate(b2(npar, cap)); b2 = 0; if (n > 0) b2(:, 1:n) = rec%sol_par(:, 1:n)
    call move_alloc(b2, rec%sol_par)
    allocate(b2(nfpar, cap)); b2 = 0; if (n > 0) b2(:, 1:n) = rec%sol_pardot(:, 1:n)
    call move_alloc(b2, rec%sol_pardot)
    allocate(b3(ndim, nnodes, cap)); b3 = 0; if (n > 0) b3(:, :, 1:n) = rec%sol_u(:, :, 1:n)
    call move_alloc(b3, rec%sol_u)
    allocate(b3(ndim, nnodes, cap)); b3 = 0; if (n > 0) b3(:, :, 1:n) = rec%sol_udot(:, :, 1:n)
    call move_alloc(b3, rec%sol_udot)
  end subroutine grow_solutions

end module continuation
