! Periodic orbits (AUTO's IPS=2), built by the engine from the problem's own
! right-hand side f(u, p): with time rescaled by the period T = PAR(11),
!
!   u' = T f(u, p) on [0, 1],   u(0) - u(1) = 0 (NBC = NDIM),
!   int_0^1 (u - u_old) . u_old' dt = 0 (NINT = 1, the phase condition),
!
! u_old the previous orbit and u_old' = T_old f(u_old, p_old) its time
! derivative at the nodes (the ODE's right-hand side; AUTO's UPOLDP). The
! right-hand side and the boundary rows are problem.f90's (eval_func,
! eval_bcnd with prob%periodic); the phase row is collocation.f90's, with
! the reference (phase_t) kept by the continuation and renewed after each
! accepted step.
module periodic
  use coathanger_kinds, only: dp
  use problem_interface, only: problem_t, eval_func
  implicit none
  private

  ! The reference orbit of the phase condition: node values and their time
  ! derivatives, (ndim, nnodes).
  type, public :: phase_t
     real(dp), allocatable :: uold(:,:), upold(:,:)
  end type phase_t

  public :: phase_from_orbit, phase_from_tangent

contains

  ! The reference from an orbit u (its nodes): u_old' = T f(u_old, p).
  subroutine phase_from_orbit(prob, u, par, ph)
    type(problem_t), intent(in) :: prob
    real(dp), intent(in) :: u(:,:), par(:)
    type(phase_t), intent(inout) :: ph
    real(dp) :: dfdu(prob%ndim, prob%ndim), dfdp(prob%ndim, prob%npar)
    integer :: i
    ph%uold = u
    if (.not. allocated(ph%upold)) allocate(ph%upold(size(u, 1), size(u, 2)))
    dfdu = 0.0_dp; dfdp = 0.0_dp
    do i = 1, size(u, 2)
       call eval_func(prob, u(:, i), par, 0, ph%upold(:, i), dfdu, dfdp)
    end do
  end subroutine phase_from_orbit

  ! The reference at a stationary orbit u (a Hopf point, where f = 0 and
  ! the orbit's derivative vanishes) leaving along the tangent udot: the
  ! derivative of the orbits ahead, u_old' = T f_u(u) udot, to first order
  ! in the amplitude (AUTO's start from an HB uses the same direction).
  subroutine phase_from_tangent(prob, u, par, udot, ph)
    type(problem_t), intent(in) :: prob
    real(dp), intent(in) :: u(:,:), par(:), udot(:,:)
    type(phase_t), intent(inout) :: ph
    real(dp) :: f(prob%ndim), dfdu(prob%ndim, prob%ndim), dfdp(prob%ndim, prob%npar)
    integer :: i
    ph%uold = u
    if (.not. allocated(ph%upold)) allocate(ph%upold(size(u, 1), size(u, 2)))
    dfdu = 0.0_dp; dfdp = 0.0_dp
    do i = 1, size(u, 2)
       call eval_func(prob, u(:, i), par, 1, f, dfdu, dfdp)
       ph%upold(:, i) = matmul(dfdu, udot(:, i))
    end do
  end subroutine phase_from_tangent

end module periodic
