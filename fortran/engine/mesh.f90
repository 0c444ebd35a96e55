! Meshes, node layout, interpolation, quadrature and mesh adaption for the
! piecewise-polynomial collocation solution (AUTO-07p layout).
!
! Conventions:
!   mesh      t(ntst+1), 1-based: 0 = t(1) < t(2) < ... < t(ntst+1) = 1;
!             interval j is [t(j), t(j+1)], h_j = t(j+1) - t(j).
!   nodes     nnodes = ntst*ncol + 1; node (j-1)*ncol + k + 1 sits at
!             t(j) + h_j*k/ncol, k = 0..ncol (last node shared with interval j+1).
!   solution  u(ndim, nnodes): on interval j, u is the degree-ncol polynomial
!             through its ncol+1 node values.
module mesh
  use coathanger_kinds, only: dp
  use, intrinsic :: ieee_arithmetic, only: ieee_is_finite
  implicit none
  private

  integer, parameter, public :: mesh_ok = 0           ! success
  integer, parameter, public :: mesh_bad_input = 1    ! sizes, mesh or u invalid
  integer, parameter, public :: mesh_adapt_failed = 2 ! new mesh degenerate; old mesh kept

  public :: uniform_mesh, node_coordinates, interpolate_solution, evaluate_solution
  public :: adapt_mesh, adapt_and_interpolate
  public :: lagrange_basis, gauss_legendre, node_quadrature_weights

  real(dp), parameter :: pi = 3.14159265358979323846264338327950288_dp
  ! Jumps of the ncol-th derivative estimate below this many rounding units
  ! are noise (e.g. exactly polynomial solutions), not solution structure.
  ! Observed worst case for exact polynomials is ~2.3 units.
  real(dp), parameter :: rounding_margin = 64.0_dp

contains

  ! ---------------------------------------------------------------- meshes

  pure subroutine uniform_mesh(ntst, t)
    integer, intent(in) :: ntst
    real(dp), intent(out) :: t(ntst + 1)
    integer :: j
    do j = 1, ntst + 1
       t(j) = real(j - 1, dp) / real(ntst, dp)
    end do
  end subroutine uniform_mesh

  pure subroutine node_coordinates(ntst, ncol, t, tnodes)
    integer, intent(in) :: ntst, ncol
    real(dp), intent(in) :: t(ntst + 1)
    real(dp), intent(out) :: tnodes(ntst * ncol + 1)
    integer :: j, k
    real(dp) :: h
    do j = 1, ntst
       h = t(j + 1) - t(j)
       do k = 0, ncol - 1
          tnodes((j - 1) * ncol + k + 1) = t(j) + h * real(k, dp) / real(ncol, dp)
       end do
    end do
    ! Exact end point, not t(ntst) + h.
    tnodes(ntst * ncol + 1) = t(ntst + 1)
  end subroutine node_coordinates

  ! ---------------------------------------------------------- interpolation

  ! Value at s in [t(1), t(ntst+1)] of the piecewise polynomial (u on mesh t).
  pure subroutine evaluate_solution(ndim, ntst, ncol, t, u, s, us)
    integer, intent(in) :: ndim, ntst, ncol
    real(dp), intent(in) :: t(ntst + 1), u(ndim, ntst * ncol + 1), s
    real(dp), intent(out) :: us(ndim)
    integer :: j, first
    real(dp) :: phi(0:ncol)
    j = find_interval(ntst, t, s)
    call lagrange_basis(ncol, (s - t(j)) / (t(j + 1) - t(j)), phi)
    first = (j - 1) * ncol + 1
    us = matmul(u(:, first:first + ncol), phi)
  end subroutine evaluate_solution

  ! Old piecewise polynomial evaluated at every node of the new mesh/ncol.
  pure subroutine interpolate_solution(ndim, ntst_old, ncol_old, t_old, u_old, &
       ntst_new, ncol_new, t_new, u_new)
    integer, intent(in) :: ndim, ntst_old, ncol_old, ntst_new, ncol_new
    real(dp), intent(in) :: t_old(ntst_old + 1), u_old(ndim, ntst_old * ncol_old + 1)
    real(dp), intent(in) :: t_new(ntst_new + 1)
    real(dp), intent(out) :: u_new(ndim, ntst_new * ncol_new + 1)
    real(dp), allocatable :: tnodes(:)
    integer :: n
    allocate (tnodes(ntst_new * ncol_new + 1))
    call node_coordinates(ntst_new, ncol_new, t_new, tnodes)
    do n = 1, size(tnodes)
       call evaluate_solution(ndim, ntst_old, ncol_old, t_old, u_old, tnodes(n), u_new(:, n))
    end do
  end subroutine interpolate_solution

  ! Interval j with t(j) <= s < t(j+1), clamped to 1..ntst (s = 1 -> ntst).
  pure integer function find_interval(ntst, t, s) result(j)
    integer, intent(in) :: ntst
    real(dp), intent(in) :: t(ntst + 1), s
    integer :: lo, hi, mid
    lo = 1
    hi = ntst + 1
    do while (hi - lo > 1)
       mid = (lo + hi) / 2
       if (t(mid) <= s) then
          lo = mid
       else
          hi = mid
       end if
    end do
    j = lo
  end function find_interval

  ! --------------------------------------------------------- mesh adaption

  ! New mesh (same ntst) equidistributing AUTO-07p's error density. When the
  ! density vanishes (solution polynomial of degree <= ncol on each interval,
  ! or ntst = 1) the mesh is kept. On failure t_new = t.
  pure subroutine adapt_mesh(ndim, ntst, ncol, t, u, t_new, status, periodic)
    integer, intent(in) :: ndim, ntst, ncol
    real(dp), intent(in) :: t(ntst + 1), u(ndim, ntst * ncol + 1)
    real(dp), intent(out) :: t_new(ntst + 1)
    integer, intent(out) :: status
    logical, intent(in), optional :: periodic
    real(dp), allocatable :: density(:)
    logical :: wrap

    t_new = t
    status = mesh_bad_input
    if (ndim < 1 .or. ntst < 1 .or. ncol < 1) return
    if (.not. is_valid_mesh(ntst, t)) return
    if (.not. all(ieee_is_finite(u))) return
    status = mesh_ok
    if (ntst == 1) return

    wrap = .false.
    if (present(periodic)) wrap = periodic
    allocate (density(ntst))
    call error_density(ndim, ntst, ncol, t, u, wrap, density)
    call equidistribute(ntst, t, density, t_new, status)
  end subroutine adapt_mesh

  ! Adapt in place: new mesh, then u and udot (tangent) interpolated onto it.
  pure subroutine adapt_and_interpolate(ndim, ntst, ncol, t, u, udot, status, periodic)
    integer, intent(in) :: ndim, ntst, ncol
    real(dp), intent(inout) :: t(ntst + 1)
    real(dp), intent(inout) :: u(ndim, ntst * ncol + 1), udot(ndim, ntst * ncol + 1)
    integer, intent(out) :: status
    logical, intent(in), optional :: periodic
    real(dp), allocatable :: t_new(:), u_old(:, :)

    allocate (t_new(ntst + 1), u_old(ndim, ntst * ncol + 1))
    call adapt_mesh(ndim, ntst, ncol, t, u, t_new, status, periodic)
    if (status /= mesh_ok) return
    if (maxval(abs(t_new - t)) <= 0.0_dp) return   ! mesh kept: no needless rounding
    u_old(:, :) = u
    call interpolate_solution(ndim, ntst, ncol, t, u_old, ntst, ncol, t_new, u)
    u_old(:, :) = udot
    call interpolate_solution(ndim, ntst, ncol, t, u_old, ntst, ncol, t_new, udot)
    t = t_new
  end subroutine adapt_and_interpolate

  ! Per-interval density ~ sum_i |u_i^(ncol+1)|^(1/(ncol+1)), from differences
  ! of the (constant per interval) ncol-th derivative between neighbours.
  ! Interval j uses neighbour j+1; the last one looks back (or wraps around).
  pure subroutine error_density(ndim, ntst, ncol, t, u, periodic, density)
    integer, intent(in) :: ndim, ntst, ncol
    real(dp), intent(in) :: t(ntst + 1), u(ndim, ntst * ncol + 1)
    logical, intent(in) :: periodic
    real(dp), intent(out) :: density(ntst)
    real(dp), allocatable :: deriv(:, :), noise(:, :), jump(:)
    real(dp) :: h(ntst), spacing, pwr
    integer :: j, jn

    allocate (deriv(ndim, ntst), noise(ndim, ntst), jump(ndim))
    call highest_derivatives(ndim, ntst, ncol, t, u, deriv, noise)
    h = t(2:ntst + 1) - t(1:ntst)
    pwr = 1.0_dp / real(ncol + 1, dp)
    do j = 1, ntst
       if (j < ntst) then
          jn = j + 1
          spacing = 0.5_dp * (h(j) + h(jn))
       else if (periodic) then
          jn = 1
          spacing = 0.5_dp * (h(j) + h(jn))
       else
          jn = j - 1
          spacing = h(j)
       end if
       jump = abs(deriv(:, jn) - deriv(:, j))
       where (jump <= noise(:, j) + noise(:, jn)) jump = 0.0_dp
       density(j) = sum((jump / spacing)**pwr)
    end do
  end subroutine error_density

  ! ncol-th derivative per interval: scaled ncol-th forward difference of the
  ! node values. noise = its rounding level; node values carry errors
  ! relative to the component's size, not to the local value.
  pure subroutine highest_derivatives(ndim, ntst, ncol, t, u, deriv, noise)
    integer, intent(in) :: ndim, ntst, ncol
    real(dp), intent(in) :: t(ntst + 1), u(ndim, ntst * ncol + 1)
    real(dp), intent(out) :: deriv(ndim, ntst), noise(ndim, ntst)
    real(dp) :: wd(0:ncol), unoise(ndim), scale
    integer :: j, k, first

    do k = 0, ncol
       wd(k) = (-1.0_dp)**(ncol - k) * binomial(ncol, k)
    end do
    unoise = rounding_margin * epsilon(1.0_dp) * sum(abs(wd)) * maxval(abs(u), dim=2)
    do j = 1, ntst
       first = (j - 1) * ncol + 1
       scale = (real(ncol, dp) / (t(j + 1) - t(j)))**ncol
       deriv(:, j) = scale * matmul(u(:, first:first + ncol), wd)
       noise(:, j) = scale * unoise
    end do
  end subroutine highest_derivatives

  ! Mesh whose intervals carry equal shares of the integral of the
  ! piecewise-constant density (its integral is piecewise linear in t).
  pure subroutine equidistribute(ntst, t, density, t_new, status)
    integer, intent(in) :: ntst
    real(dp), intent(in) :: t(ntst + 1), density(ntst)
    real(dp), intent(out) :: t_new(ntst + 1)
    integer, intent(out) :: status
    real(dp) :: cumulative(ntst + 1), target, below, above
    integer :: j, m

    t_new = t
    status = mesh_ok
    cumulative(1) = 0.0_dp
    do j = 1, ntst
       cumulative(j + 1) = cumulative(j) + (t(j + 1) - t(j)) * density(j)
    end do
    if (.not. cumulative(ntst + 1) > 0.0_dp) return   ! nothing to resolve

    j = 1
    do m = 1, ntst - 1
       target = cumulative(ntst + 1) * real(m, dp) / real(ntst, dp)
       ! Strict: never lands in an interval of zero density.
       do while (j < ntst .and. cumulative(j + 1) <= target)
          j = j + 1
       end do
       below = target - cumulative(j)
       above = cumulative(j + 1) - target
       ! Measure from the nearer end for accuracy.
       if (below <= above) then
          t_new(m + 1) = t(j) + below / density(j)
       else
          t_new(m + 1) = t(j + 1) - above / density(j)
       end if
       t_new(m + 1) = min(max(t_new(m + 1), t(j)), t(j + 1))
    end do

    if (.not. is_valid_mesh(ntst, t_new)) then
       t_new = t
       status = mesh_adapt_failed
    end if
  end subroutine equidistribute

  pure logical function is_valid_mesh(ntst, t)
    integer, intent(in) :: ntst
    real(dp), intent(in) :: t(ntst + 1)
    is_valid_mesh = all(ieee_is_finite(t))
    if (is_valid_mesh) is_valid_mesh = all(t(2:ntst + 1) > t(1:ntst))
  end function is_valid_mesh

  pure real(dp) function binomial(n, k)
    integer, intent(in) :: n, k
    integer :: i
    binomial = 1.0_dp
    do i = 1, k
       binomial = binomial * real(n - k + i, dp) / real(i, dp)
    end do
  end function binomial

  ! ---------------------------------------------------- basis and quadrature

  ! Lagrange polynomials on the nodes k/ncol, k = 0..ncol, and their
  ! derivatives at z. Products without divisions by (x - m): exact at nodes.
  pure subroutine lagrange_basis(ncol, z, phi, dphi)
    integer, intent(in) :: ncol
    real(dp), intent(in) :: z
    real(dp), intent(out) :: phi(0:ncol)
    real(dp), intent(out), optional :: dphi(0:ncol)
    real(dp) :: x, p, dprod, denom
    integer :: k, m

    x = real(ncol, dp) * z
    do k = 0, ncol
       p = 1.0_dp
       dprod = 0.0_dp
       denom = 1.0_dp
       do m = 0, ncol
          if (m == k) cycle
          dprod = dprod * (x - m) + p   ! product rule, running
          p = p * (x - m)
          denom = denom * real(k - m, dp)
       end do
       phi(k) = p / denom
       if (present(dphi)) dphi(k) = real(ncol, dp) * dprod / denom
    end do
  end subroutine lagrange_basis

  ! n-point Gauss-Legendre rule on [0,1], nodes ascending. Newton on P_n for
  ! the positive roots of [-1,1]; the rest by symmetry so the rule is exactly
  ! symmetric.
  pure subroutine gauss_legendre(n, z, w)
    integer, intent(in) :: n
    real(dp), intent(out) :: z(n), w(n)
    real(dp) :: x, pn, dpn
    integer :: i

    do i = 1, (n + 1) / 2
       x = cos(pi * (real(i, dp) - 0.25_dp) / (real(n, dp) + 0.5_dp))
       if (2 * i == n + 1) then
          x = 0.0_dp   ! middle root of odd n, exact
       else
          call legendre_root(n, x)
       end if
       call legendre(n, x, pn, dpn)
       ! Root i (descending in [-1,1]) maps to index n+1-i ascending in [0,1].
       z(n + 1 - i) = 0.5_dp + 0.5_dp * x
       z(i) = 0.5_dp - 0.5_dp * x
       w(i) = 1.0_dp / ((1.0_dp - x * x) * dpn * dpn)
       w(n + 1 - i) = w(i)
    end do
  end subroutine gauss_legendre

  pure subroutine legendre_root(n, x)
    integer, intent(in) :: n
    real(dp), intent(inout) :: x
    real(dp) :: pn, dpn, step
    integer :: iter
    do iter = 1, 100
       call legendre(n, x, pn, dpn)
       step = pn / dpn
       x = x - step
       if (abs(step) <= 2.0_dp * epsilon(1.0_dp) * abs(x)) exit
    end do
  end subroutine legendre_root

  ! P_n(x) and P_n'(x) by the three-term recurrence.
  pure subroutine legendre(n, x, pn, dpn)
    integer, intent(in) :: n
    real(dp), intent(in) :: x
    real(dp), intent(out) :: pn, dpn
    real(dp) :: p_prev, p_next
    integer :: k
    p_prev = 1.0_dp
    pn = x
    do k = 1, n - 1
       p_next = (real(2 * k + 1, dp) * x * pn - real(k, dp) * p_prev) / real(k + 1, dp)
       p_prev = pn
       pn = p_next
    end do
    if (n == 0) pn = 1.0_dp
    dpn = real(n, dp) * (x * pn - p_prev) / (x * x - 1.0_dp)
  end subroutine legendre

  ! Weights wq(0:ncol) of the interpolatory rule on the nodes k/ncol
  ! (Newton-Cotes): exact integrals of the Lagrange basis by Gauss.
  pure subroutine node_quadrature_weights(ncol, wq)
    integer, intent(in) :: ncol
    real(dp), intent(out) :: wq(0:ncol)
    real(dp) :: zg(ncol / 2 + 1), wg(ncol / 2 + 1), phi(0:ncol)
    integer :: g

    call gauss_legendre(size(zg), zg, wg)
    wq = 0.0_dp
    do g = 1, size(zg)
       call lagrange_basis(ncol, zg(g), phi)
       wq = wq + wg(g) * phi
    end do
    wq = 0.5_dp * (wq + wq(ncol:0:-1))   ! exact mirror symmetry
  end subroutine node_quadrature_weights

end module mesh
