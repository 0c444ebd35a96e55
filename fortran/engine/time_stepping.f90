! Implicit time steps of a PDE written as a first-order system in s
! (Rothe's method): each step is a BVP in s, solved by the engine's
! collocation, Newton iteration and ABD solver on a fixed mesh.
!
! Scheme: implicit midpoint. The step BVP's unknown is the s-state at the
! midpoint t + dt/2,  U' = f(U, d, p),  b(U(0), U(1), d(0), d(1), p) = 0,
! with the data d (the previous step's values: states, rates) given at
! every Gauss point and at the two ends, and dt = par(dt_index). The model
! writes the midpoint rule into f, b and its data update d_new =
! g(U, d, p); the driver then keeps the nodal state u(t + dt) = 2 U - u(t)
! (U is the midpoint by construction). Gauss points are the same at every
! step (fixed mesh), so no data is ever interpolated.
!
! A step whose Newton iteration fails is retried as two steps of half the
! size, down to max_halvings halvings; the caller learns how often.
module time_stepping
  use iso_c_binding, only: c_int, c_double, c_char, c_intptr_t, c_funptr, c_f_procpointer
  use coathanger_kinds, only: dp
  use, intrinsic :: ieee_arithmetic, only: ieee_is_nan
  use problem_interface, only: problem_t, problem_with_data
  use collocation, only: collocation_t, collocation_setup, collocation_evaluate
  use abd_solver, only: abd_system, abd_allocate, abd_factor, abd_solve
  implicit none
  private

  abstract interface
     subroutine update_routine(ndim, u, ndata, d, npar, par, dnew) bind(c)
       import :: c_int, c_double
       integer(c_int), value :: ndim, ndata, npar
       real(c_double), intent(in) :: u(ndim), d(ndata), par(npar)
       real(c_double), intent(inout) :: dnew(ndata)
     end subroutine update_routine
  end interface

  integer, parameter, public :: step_ok = 0, step_failed = 1, step_input = 2

  type, public :: time_stepper_t
     type(problem_t) :: prob
     procedure(update_routine), pointer, nopass :: update => null()
     type(collocation_t) :: col
     type(abd_system) :: sys
     integer :: dt_index = 0, itmax = 10, max_halvings = 8
     ! Newton converges when max|dU| <= eps (1 + max|U|).
     real(dp) :: eps = 1.0e-11_dp
     real(dp), allocatable :: r_coll(:,:), r_bc(:), r_dense(:), dx(:,:)
  end type time_stepper_t

  type, public :: step_report_t
     integer :: status = step_ok
     character(len=256) :: message = ''
     ! Substeps taken, the most halvings any needed, Newton iterations, and
     ! the time advanced (dt on success; less when the step failed part way).
     integer :: nsub = 0, nhalvings = 0, nnewton = 0
     real(dp) :: advanced = 0.0_dp
  end type step_report_t

  public :: stepper_setup, time_step, coathanger_time_step, coathanger_gauss_values

contains

  ! The stepper for a problem with data on the mesh t (ntst+1 points, ncol
  ! Gauss points per interval).
  subroutine stepper_setup(ts, prob, update, dt_index, ntst, ncol, t)
    type(time_stepper_t), intent(out) :: ts
    type(problem_t), intent(in) :: prob
    procedure(update_routine) :: update
    integer, intent(in) :: dt_index, ntst, ncol
    real(dp), intent(in) :: t(ntst + 1)
    ts%prob = prob
    ts%update => update
    ts%dt_index = dt_index
    call collocation_setup(ts%col, prob%ndim, ntst, ncol, t)
    call abd_allocate(ts%sys, prob%ndim, ntst, ncol, 0, prob%nbc, 0)
    ts%sys%want_det = .false.
    allocate(ts%r_coll(ncol * prob%ndim, ntst), ts%r_bc(prob%nbc), ts%r_dense(0))
    allocate(ts%dx(prob%ndim, ts%col%nnodes))
  end subroutine stepper_setup

  ! Newton's iteration on the step BVP with time step h from the guess umid.
  subroutine solve_step(ts, umid, par, data, data_ends, nit, ok, why)
    type(time_stepper_t), intent(inout) :: ts
    real(dp), intent(inout) :: umid(:,:)
    real(dp), intent(in) :: par(:), data(:,:,:), data_ends(:,:)
    integer, intent(out) :: nit
    logical, intent(out) :: ok
    character(len=*), intent(out) :: why
    integer :: it, info, icp(0)
    real(dp) :: xp(0), du, du_last
    ok = .false.
    du_last = huge(1.0_dp)
    why = ''
    nit = 0
    do it = 1, ts%itmax
       call collocation_evaluate(ts%col, ts%prob, umid, par, icp, .true., ts%sys, ts%r_coll, ts%r_bc, &
            ts%r_dense, data=data, data_ends=data_ends)
       if (any(ieee_is_nan(ts%r_coll)) .or. any(ieee_is_nan(ts%r_bc))) then
          why = 'NaN in the step''s right-hand side or boundary conditions'
          return
       end if
       call abd_factor(ts%sys, info)
       if (info /= 0) then
          why = 'singular Jacobian of the step'
          return
       end if
       if (ieee_is_nan(ts%sys%log_det)) then
          why = 'NaN in the step''s Jacobian'
          return
       end if
       call abd_solve(ts%sys, ts%r_coll, ts%r_bc, ts%r_dense, ts%dx, xp)
       nit = it
       if (any(ieee_is_nan(ts%dx))) then
          why = 'NaN in the Newton correction'
          return
       end if
       umid = umid - ts%dx
       du = maxval(abs(ts%dx)) / (1.0_dp + maxval(abs(umid)))
       ! Small time steps make the step BVP ill-conditioned (terms 1/dt^2):
       ! roundoff then floors the corrections above eps. A correction that
       ! has stopped shrinking (less than halved) below 1e3 eps is that floor.
       if (du <= ts%eps .or. (it >= 3 .and. du > 0.5_dp * du_last .and. du <= 1.0e3_dp * ts%eps)) then
          ok = .true.
          return
       end if
       du_last = du
    end do
    write (why, '(a, i0, a)') 'Newton did not converge in ', ts%itmax, ' iterations'
  end subroutine solve_step

  ! The data after a solved step: g(U, d, p) at every Gauss point and end.
  subroutine update_data(ts, umid, par, data, data_ends)
    type(time_stepper_t), intent(in) :: ts
    real(dp), intent(in) :: umid(:,:), par(:)
    real(dp), intent(inout) :: data(:,:,:), data_ends(:,:)
    integer :: i, j, base, ndim, ndata, ncol
    real(dp) :: uc(ts%prob%ndim), dnew(ts%prob%ndata)
    ndim = ts%prob%ndim; ndata = ts%prob%ndata; ncol = ts%col%ncol
    do j = 1, ts%col%ntst
       base = (j - 1) * ncol
       do i = 1, ncol
          uc = matmul(umid(:, base + 1:base + ncol + 1), ts%col%phi(:, i))
          call ts%update(ndim, uc, ndata, data(:, i, j), ts%prob%npar, par, dnew)
          data(:, i, j) = dnew
       end do
    end do
    call ts%update(ndim, umid(:, 1), ndata, data_ends(:, 1), ts%prob%npar, par, dnew)
    data_ends(:, 1) = dnew
    call ts%update(ndim, umid(:, ts%col%nnodes), ndata, data_ends(:, 2), ts%prob%npar, par, dnew)
    data_ends(:, 2) = dnew
  end subroutine update_data

  ! One step of size dt from the nodal state u and the data (all updated in
  ! place to the time reached); umid: the guess of the midpoint state on
  ! entry, the last substep's on return. par(dt_index) is overwritten by the
  ! substep size used last. On failure u and the data stay at the last
  ! completed substep, rep%advanced telling how far that is.
  subroutine time_step(ts, dt, u, data, data_ends, umid, par, rep)
    type(time_stepper_t), intent(inout) :: ts
    real(dp), intent(in) :: dt
    real(dp), intent(inout) :: u(:,:), data(:,:,:), data_ends(:,:), umid(:,:), par(:)
    type(step_report_t), intent(out) :: rep
    real(dp) :: h, remaining, guess(size(u, 1), size(u, 2))
    integer :: depth, nit
    logical :: ok
    character(len=200) :: why
    remaining = dt
    h = dt
    depth = 0
    guess = umid
    do while (remaining > 0.0_dp)
       h = min(h, remaining)
       par(ts%dt_index) = h
       call solve_step(ts, guess, par, data, data_ends, nit, ok, why)
       rep%nnewton = rep%nnewton + nit
       if (.not. ok) then
          if (depth >= ts%max_halvings) then
             rep%status = step_failed
             write (rep%message, '(a, i0, a, es10.3, a)') 'time step failed after ', depth, &
                  ' halvings (last step ', h, '): ' // trim(why)
             return
          end if
          depth = depth + 1
          rep%nhalvings = max(rep%nhalvings, depth)
          h = 0.5_dp * h
          ! The state at the substep's start: a guess of its midpoint as good as any.
          guess = u
          cycle
       end if
       call update_data(ts, guess, par, data, data_ends)
       u = 2.0_dp * guess - u
       umid = guess
       rep%nsub = rep%nsub + 1
       rep%advanced = rep%advanced + h
       ! dt is a power of two times h: the remainder is exact.
       remaining = dt - rep%advanced
    end do
    if (rep%nhalvings > 0) write (rep%message, '(a, i0, a)') 'the step was halved ', rep%nhalvings, &
         ' times (Newton failed at the full step)'
  end subroutine time_step

  ! The face to Python (ctypes): nsteps steps of size dt of the problem whose
  ! routines are at func_addr, bcnd_addr (with data) and update_addr. The
  ! arrays are updated in place; out_int = [status, nsub, max halvings,
  ! nnewton, steps completed], out_real = [time advanced].
  subroutine coathanger_time_step(func_addr, bcnd_addr, update_addr, ndim, ndata, nbc, npar, dt_index, &
       ntst, ncol, t, u, data, data_ends, umid, par, dt, nsteps, eps, itmax, max_halvings, &
       out_int, out_real, message, message_len) bind(c, name='coathanger_time_step')
    integer(c_intptr_t), value :: func_addr, bcnd_addr, update_addr
    integer(c_int), value :: ndim, ndata, nbc, npar, dt_index, ntst, ncol, nsteps, itmax, max_halvings
    integer(c_int), value :: message_len
    real(c_double), intent(in) :: t(ntst + 1)
    real(c_double), intent(inout) :: u(ndim, ntst * ncol + 1), data(ndata, ncol, ntst), data_ends(ndata, 2)
    real(c_double), intent(inout) :: umid(ndim, ntst * ncol + 1), par(npar)
    real(c_double), value :: dt, eps
    integer(c_int), intent(out) :: out_int(5)
    real(c_double), intent(out) :: out_real(1)
    character(kind=c_char), intent(out) :: message(message_len)
    type(problem_t) :: prob
    type(time_stepper_t) :: ts
    type(step_report_t) :: rep
    procedure(update_routine), pointer :: update
    type(c_funptr) :: fp
    integer :: k, n
    character(len=256) :: msg
    out_int = 0
    out_real = 0.0_dp
    msg = ''
    if (func_addr == 0 .or. bcnd_addr == 0 .or. update_addr == 0) then
       msg = 'a problem routine address is null'
    else if (ndim < 1 .or. ndata < 1 .or. nbc /= ndim) then
       msg = 'a time step needs NDIM >= 1, NDATA >= 1 and NBC = NDIM'
    else if (dt_index < 1 .or. dt_index > npar) then
       msg = 'the time step''s parameter slot is outside 1..NPAR'
    else if (ntst < 1 .or. ncol < 2 .or. ncol > 7) then
       msg = 'NTST must be >= 1 and NCOL in 2..7'
    else if (t(1) /= 0.0_dp .or. t(ntst + 1) /= 1.0_dp .or. any(t(2:) <= t(:ntst))) then
       msg = 'the mesh must increase from 0 to 1'
    else if (.not. (dt > 0.0_dp) .or. nsteps < 1 .or. itmax < 1 .or. max_halvings < 0 .or. &
         .not. (eps > 0.0_dp)) then
       msg = 'dt and eps must be > 0, nsteps and itmax >= 1, max_halvings >= 0'
    end if
    if (msg /= '') then
       out_int(1) = step_input
       call put_message(msg)
       return
    end if
    call problem_with_data(prob, func_addr, bcnd_addr, ndim, ndata, nbc, npar)
    fp = transfer(update_addr, fp)
    call c_f_procpointer(fp, update)
    call stepper_setup(ts, prob, update, dt_index, ntst, ncol, t)
    ts%eps = eps
    ts%itmax = itmax
    ts%max_halvings = max_halvings
    do k = 1, nsteps
       call time_step(ts, dt, u, data, data_ends, umid, par, rep)
       out_int(2) = out_int(2) + rep%nsub
       out_int(3) = max(out_int(3), rep%nhalvings)
       out_int(4) = out_int(4) + rep%nnewton
       out_real(1) = out_real(1) + rep%advanced
       if (rep%message /= '') msg = rep%message
       if (rep%status /= step_ok) then
          out_int(1) = rep%status
          exit
       end if
       out_int(5) = k
    end do
    call put_message(msg)
  contains
    subroutine put_message(text)
      character(len=*), intent(in) :: text
      n = min(int(message_len), len_trim(text))
      message = ' '
      do k = 1, n
         message(k) = text(k:k)
      end do
    end subroutine put_message
  end subroutine coathanger_time_step

  ! A nodal solution u at the Gauss points the time step's data live on:
  ! ug(ndim, ncol, ntst) and its s-derivative dug, with the points sg(ncol, ntst).
  subroutine coathanger_gauss_values(ndim, ntst, ncol, t, u, ug, dug, sg) bind(c, name='coathanger_gauss_values')
    integer(c_int), value :: ndim, ntst, ncol
    real(c_double), intent(in) :: t(ntst + 1), u(ndim, ntst * ncol + 1)
    real(c_double), intent(out) :: ug(ndim, ncol, ntst), dug(ndim, ncol, ntst), sg(ncol, ntst)
    type(collocation_t) :: col
    real(dp) :: nodes(0:ncol)
    integer :: i, j, base
    call collocation_setup(col, ndim, ntst, ncol, t)
    nodes = [(real(i, dp) / ncol, i = 0, ncol)]
    do j = 1, ntst
       base = (j - 1) * ncol
       do i = 1, ncol
          ug(:, i, j) = matmul(u(:, base + 1:base + ncol + 1), col%phi(:, i))
          dug(:, i, j) = matmul(u(:, base + 1:base + ncol + 1), col%dphi(:, i)) / (t(j + 1) - t(j))
          sg(i, j) = t(j) + (t(j + 1) - t(j)) * dot_product(nodes, col%phi(:, i))
       end do
    end do
  end subroutine coathanger_gauss_values

end module time_stepping
