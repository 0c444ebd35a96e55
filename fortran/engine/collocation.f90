! Gauss-Legendre collocation: residual and Jacobian of the discretised BVP.
!
! On interval j (width h) the solution is the polynomial through its ncol+1
! equally spaced nodes; the ODE is imposed at the ncol Gauss points:
!   sum_k u_k dphi_k(z_i) - h f(sum_k u_k phi_k(z_i), p) = 0.
! Integral conditions use the node quadrature (exact for degree ncol).
module collocation
  use coathanger_kinds, only: dp
  use problem_interface, only: problem_t, eval_func, eval_bcnd
  use abd_solver, only: abd_system
  use mesh, only: gauss_legendre, lagrange_basis, node_quadrature_weights
  use periodic, only: phase_t
  implicit none
  private

  type, public :: collocation_t
     integer :: ndim = 0, ntst = 0, ncol = 0, nnodes = 0
     real(dp), allocatable :: t(:)          ! mesh, t(1) = 0 .. t(ntst+1) = 1
     real(dp), allocatable :: phi(:,:)      ! (0:ncol, ncol) basis at Gauss points
     real(dp), allocatable :: dphi(:,:)
     real(dp), allocatable :: wq(:)         ! (0:ncol) node quadrature on [0,1]
     real(dp), allocatable :: wnode(:)      ! (nnodes) quadrature weights on [0,1]
  end type collocation_t

  public :: collocation_setup, collocation_set_mesh, collocation_evaluate, node_block, interval_block

contains

  subroutine collocation_setup(col, ndim, ntst, ncol, t)
    type(collocation_t), intent(out) :: col
    integer, intent(in) :: ndim, ntst, ncol
    real(dp), intent(in) :: t(ntst + 1)
    real(dp) :: zg(ncol), wg(ncol)
    integer :: i
    col%ndim = ndim; col%ntst = ntst; col%ncol = ncol
    col%nnodes = ntst * ncol + 1
    allocate(col%phi(0:ncol, ncol), col%dphi(0:ncol, ncol), col%wq(0:ncol))
    call gauss_legendre(ncol, zg, wg)
    do i = 1, ncol
       call lagrange_basis(ncol, zg(i), col%phi(:, i), col%dphi(:, i))
    end do
    call node_quadrature_weights(ncol, col%wq)
    allocate(col%t(ntst + 1), col%wnode(col%nnodes))
    call collocation_set_mesh(col, t)
  end subroutine collocation_setup

  subroutine collocation_set_mesh(col, t)
    type(collocation_t), intent(inout) :: col
    real(dp), intent(in) :: t(:)
    integer :: j, base
    real(dp) :: h
    col%t = t
    col%wnode = 0.0_dp
    do j = 1, col%ntst
       h = t(j + 1) - t(j)
       base = (j - 1) * col%ncol
       col%wnode(base + 1:base + col%ncol + 1) = col%wnode(base + 1:base + col%ncol + 1) + h * col%wq
    end do
  end subroutine collocation_set_mesh

  ! Where node i lives in the ABD system: a mesh node m (kind 0) or interior
  ! columns of interval j starting at column c (kind 1).
  subroutine node_block(col, i, kind, j, c)
    type(collocation_t), intent(in) :: col
    integer, intent(in) :: i
    integer, intent(out) :: kind, j, c
    integer :: k
    k = mod(i - 1, col%ncol)
    if (k == 0) then
       kind = 0
       j = (i - 1) / col%ncol
       c = 0
    else
       kind = 1
       j = (i - 1) / col%ncol + 1
       c = (k - 1) * col%ndim
    end if
  end subroutine node_block

  ! Interval j's collocation residual r (ncol*ndim) and, with jacobian, its
  ! block blk (ncol*ndim rows; columns [interior nodes | left | right |
  ! free parameters], the layout of abd_system%coll).
  ! data(:, i): the problem's data at Gauss point i of the interval.
  subroutine interval_block(col, prob, u, par, icp, j, jacobian, r, blk, data)
    type(collocation_t), intent(in) :: col
    type(problem_t), intent(in) :: prob
    real(dp), intent(in) :: u(:,:), par(:)
    integer, intent(in) :: icp(:), j
    logical, intent(in) :: jacobian
    real(dp), intent(out) :: r(:)
    real(dp), intent(inout) :: blk(:,:)
    real(dp), intent(in), optional :: data(:,:)
    integer :: ndim, ncol, n, i, k, m, base, c, ijac
    real(dp) :: h, uc(prob%ndim), du(prob%ndim), f(prob%ndim)
    real(dp) :: dfdu(prob%ndim, prob%ndim), dfdp(prob%ndim, prob%npar)
    ndim = prob%ndim; ncol = col%ncol
    n = (ncol - 1) * ndim
    ijac = merge(2, 0, jacobian)
    dfdu = 0.0_dp; dfdp = 0.0_dp
    h = col%t(j + 1) - col%t(j)
    base = (j - 1) * ncol
    do i = 1, ncol
       uc = matmul(u(:, base + 1:base + ncol + 1), col%phi(:, i))
       du = matmul(u(:, base + 1:base + ncol + 1), col%dphi(:, i))
       if (present(data)) then
          call eval_func(prob, uc, par, ijac, f, dfdu, dfdp, data(:, i))
       else
          call eval_func(prob, uc, par, ijac, f, dfdu, dfdp)
       end if
       r((i - 1) * ndim + 1:i * ndim) = du - h * f
       if (.not. jacobian) cycle
       do k = 0, ncol
          if (k == 0) then
             c = n
          else if (k == ncol) then
             c = n + ndim
          else
             c = (k - 1) * ndim
          end if
          associate (b => blk((i - 1) * ndim + 1:i * ndim, c + 1:c + ndim))
            b = -h * col%phi(k, i) * dfdu
            do m = 1, ndim
               b(m, m) = b(m, m) + col%dphi(k, i)
            end do
          end associate
       end do
       do m = 1, size(icp)
          blk((i - 1) * ndim + 1:i * ndim, n + 2 * ndim + m) = -h * dfdp(:, icp(m))
       end do
    end do
  end subroutine interval_block

  ! Residuals r_coll, r_bc, r_dense(1:nint) at (u, par); with jacobian the
  ! blocks of sys as well (its dense rows 1:nint; the caller owns the last row).
  ! A periodic problem's one integral condition is the phase condition
  ! against phase (periodic.f90), which it then needs; its own conditions
  ! see phase's reference as well if prob%ic_reference.
  ! A problem with data (prob%ndata > 0) needs data(ndata, ncol, ntst) at the
  ! Gauss points and data_ends(ndata, 2) at s = 0 and 1.
  subroutine collocation_evaluate(col, prob, u, par, icp, jacobian, sys, r_coll, r_bc, r_dense, phase, &
       data, data_ends)
    type(collocation_t), intent(in) :: col
    type(problem_t), intent(in) :: prob
    real(dp), intent(in) :: u(:,:), par(:)
    integer, intent(in) :: icp(:)
    logical, intent(in) :: jacobian
    type(abd_system), intent(inout) :: sys
    real(dp), intent(out) :: r_coll(:,:), r_bc(:), r_dense(:)
    type(phase_t), intent(in), optional :: phase
    real(dp), intent(in), optional :: data(:,:,:), data_ends(:,:)
    integer :: ndim, npar, j, i, m, c, ijac, nfpar, kind, jj, nint, n
    real(dp) :: fb(prob%nbc), db0(prob%nbc, prob%ndim), db1(prob%nbc, prob%ndim), dbp(prob%nbc, prob%npar)
    real(dp) :: fi(max(1, prob%nint)), didu(max(1, prob%nint), prob%ndim), didp(max(1, prob%nint), prob%npar)
    real(dp) :: uref(2 * prob%ndim), didr(max(1, prob%nint - 1), 2 * prob%ndim)
    ndim = prob%ndim; npar = prob%npar; nint = prob%nint
    nfpar = size(icp)
    ijac = merge(2, 0, jacobian)
    ! Every collocation block is written below; only the dense rows accumulate.
    if (jacobian) then
       sys%dense_int(1:nint, :, :) = 0.0_dp
       sys%dense_mesh(1:nint, :, :) = 0.0_dp
       sys%dense_p(1:nint, :) = 0.0_dp
    end if
    do j = 1, col%ntst
       if (present(data)) then
          call interval_block(col, prob, u, par, icp, j, jacobian, r_coll(:, j), sys%coll(:, :, j), data(:, :, j))
       else
          call interval_block(col, prob, u, par, icp, j, jacobian, r_coll(:, j), sys%coll(:, :, j))
       end if
    end do
    db0 = 0.0_dp; db1 = 0.0_dp; dbp = 0.0_dp
    if (present(data_ends)) then
       call eval_bcnd(prob, u(:, 1), u(:, col%nnodes), par, ijac, fb, db0, db1, dbp, data_ends(:, 1), data_ends(:, 2))
    else
       call eval_bcnd(prob, u(:, 1), u(:, col%nnodes), par, ijac, fb, db0, db1, dbp)
    end if
    r_bc = fb
    if (jacobian) then
       sys%bc(:, 1:ndim) = db0
       sys%bc(:, ndim + 1:2 * ndim) = db1
       do m = 1, nfpar
          sys%bc(:, 2 * ndim + m) = dbp(:, icp(m))
       end do
    end if
    if (nint == 0) return
    r_dense(1:nint) = 0.0_dp
    didu = 0.0_dp; didp = 0.0_dp
    do i = 1, col%nnodes
       if (prob%periodic) then
          ! int (u - u_old) . u_old' dt over the orbit's components
          n = prob%nphase
          fi(1) = sum((u(1:n, i) - phase%uold(1:n, i)) * phase%upold(1:n, i))
          didu(1, 1:n) = phase%upold(1:n, i)
          if (nint > 1) then
             m = prob%npar_model
             if (prob%ic_reference) then
                uref(1:ndim) = u(:, i)
                uref(ndim + 1:) = phase%uold(:, i)
                didr = 0.0_dp
                call prob%icnd(2 * ndim, uref, m, par(1:m), nint - 1, ijac, fi(2:nint), didr, &
                     didp(2:nint, 1:m))
                didu(2:nint, :) = didr(:, 1:ndim)
             else
                call prob%icnd(ndim, u(:, i), m, par(1:m), nint - 1, ijac, fi(2:nint), didu(2:nint, :), &
                     didp(2:nint, 1:m))
             end if
          end if
       else
          call prob%icnd(ndim, u(:, i), npar, par, nint, ijac, fi, didu, didp)
       end if
       r_dense(1:nint) = r_dense(1:nint) + col%wnode(i) * fi(1:nint)
       if (.not. jacobian) cycle
       call node_block(col, i, kind, jj, c)
       if (kind == 0) then
          sys%dense_mesh(1:nint, :, jj) = sys%dense_mesh(1:nint, :, jj) + col%wnode(i) * didu(1:nint, :)
       else
          sys%dense_int(1:nint, c + 1:c + ndim, jj) = col%wnode(i) * didu(1:nint, :)
       end if
       do m = 1, nfpar
          sys%dense_p(1:nint, m) = sys%dense_p(1:nint, m) + col%wnode(i) * didp(1:nint, icp(m))
       end do
    end do
  end subroutine collocation_evaluate

end module collocation
