! Floquet multipliers of a periodic orbit (periodic.f90) from its own
! collocation system. On interval j the collocation equations of the
! linearisation v' = T f_u(u(t)) v (the interval's Jacobian block, the
! parameters fixed) are NCOL*NDIM equations in the interval's NCOL+1 nodes;
! eliminating the NCOL-1 interior nodes (condensation) leaves the map from
! the left mesh node to the right one, v_{j+1} = A_j v_j. The monodromy
! matrix is the product M = A_NTST ... A_1, never formed: a periodic Schur
! form by orthogonal (subspace) iteration on the sequence, Q_j R_j = A_j
! Q_{j-1} (QR, R_j with a positive diagonal), repeated with Q_0 = Q_NTST
! until Z = Q_0^T Q_NTST is block diagonal (1x1 blocks +-1 for real
! multipliers, 2x2 rotations for complex pairs). Then Q_0^T M Q_0 = Z R_NTST
! ... R_1 is block upper triangular, and a real multiplier is Z_ii times
! the product of the NTST pivots R_j(i,i): full relative accuracy whatever
! its modulus (multipliers spanning 1e+-20 and more), as in Fairgrieve and
! Jepson's method. Blocks that have not separated after max_sweeps sweeps
! (multipliers of nearly equal modulus) get their eigenvalues from the
! block's product, formed: accurate, as their moduli are alike. The
! discretisation error is the collocation's (order 2 NCOL in NTST).
module floquet
  use coathanger_kinds, only: dp
  use problem_interface, only: problem_t
  use collocation, only: collocation_t, interval_block
  implicit none
  private

  ! The periodic Schur iteration: sweeps at most, and the size of Z's
  ! lower-left entries (Z orthogonal) below which its blocks have separated.
  integer, parameter :: max_sweeps = 100
  real(dp), parameter :: split_tol = 64.0_dp * epsilon(1.0_dp)

  public :: floquet_multipliers

contains

  ! The NDIM multipliers mu of the orbit u (node values, on col's mesh) at
  ! par, ordered as AUTO prints them: the one nearest 1 (the trivial one,
  ! exactly 1 for the exact orbit) first, the others by the distance of |mu|
  ! from 1, complex pairs together. info /= 0: a singular interval block
  ! (info > 0, the interval) or a dgeev failure (info < 0).
  subroutine floquet_multipliers(col, prob, u, par, icp, mu, info)
    type(collocation_t), intent(in) :: col
    type(problem_t), intent(in) :: prob
    real(dp), intent(in) :: u(:,:), par(:)
    integer, intent(in) :: icp(:)
    complex(dp), intent(out) :: mu(:)
    integer, intent(out) :: info
    integer :: ndim, ncoll, n, j, k, i, piv(col%ncol * prob%ndim)
    real(dp) :: blk(col%ncol * prob%ndim, (col%ncol + 1) * prob%ndim + size(icp))
    real(dp) :: r(col%ncol * prob%ndim), a(col%ncol * prob%ndim, col%ncol * prob%ndim)
    real(dp) :: x(col%ncol * prob%ndim, prob%ndim)
    real(dp), allocatable :: maps(:,:,:)
    complex(dp) :: z
    real(dp) :: key(prob%ndim), kz
    ndim = prob%ndim
    ncoll = col%ncol * ndim
    n = ncoll - ndim
    mu = (0.0_dp, 0.0_dp)
    allocate(maps(ndim, ndim, col%ntst))
    blk = 0.0_dp
    do j = 1, col%ntst
       call interval_block(col, prob, u, par, icp, j, .true., r, blk)
       ! [interior | right] x = -left: the interior nodes and the right mesh
       ! node in terms of the left one.
       a(:, 1:n) = blk(:, 1:n)
       a(:, n + 1:) = blk(:, n + ndim + 1:n + 2 * ndim)
       x = -blk(:, n + 1:n + ndim)
       call dgesv(ncoll, ndim, a, ncoll, piv, x, ncoll, info)
       if (info /= 0) then
          info = j
          return
       end if
       maps(:, :, j) = x(n + 1:, :)
    end do
    call product_eigenvalues(maps, mu, info)
    if (info /= 0) return
    ! The trivial multiplier first, then by ||mu| - 1| (insertion sort:
    ! stable, so conjugate pairs stay together).
    k = minloc(abs(mu - (1.0_dp, 0.0_dp)), dim=1)
    z = mu(1); mu(1) = mu(k); mu(k) = z
    key = abs(abs(mu) - 1.0_dp)
    do i = 3, ndim
       z = mu(i); kz = key(i)
       k = i - 1
       do while (k >= 2)
          if (key(k) <= kz) exit
          mu(k + 1) = mu(k); key(k + 1) = key(k)
          k = k - 1
       end do
       mu(k + 1) = z; key(k + 1) = kz
    end do
  end subroutine floquet_multipliers

  ! The eigenvalues lam (n) of the product a(:,:,m) ... a(:,:,1) of the
  ! sequence a (n, n, m) by the periodic Schur iteration described above;
  ! info = -1 if LAPACK fails or a pivot is not finite.
  subroutine product_eigenvalues(a, lam, info)
    real(dp), intent(in) :: a(:,:,:)
    complex(dp), intent(out) :: lam(:)
    integer, intent(out) :: info
    integer :: n, m, j, i, sweep, lo, hi, nb, lwork
    real(dp) :: q0(size(a, 1), size(a, 1)), q(size(a, 1), size(a, 1)), zq(size(a, 1), size(a, 1))
    real(dp) :: rr(size(a, 1), size(a, 1), size(a, 3)), tau(size(a, 1)), work(64 * size(a, 1))
    real(dp) :: b(size(a, 1), size(a, 1)), wr(size(a, 1)), wi(size(a, 1)), vdum(1, 1)
    real(dp) :: logscale, s
    logical :: split(0:size(a, 1))
    n = size(a, 1); m = size(a, 3)
    lwork = size(work)
    info = 0
    q0 = 0.0_dp
    do i = 1, n
       q0(i, i) = 1.0_dp
    end do
    do sweep = 1, max_sweeps
       q = q0
       do j = 1, m
          q = matmul(a(:, :, j), q)
          call dgeqrf(n, n, q, n, tau, work, lwork, info)
          if (info /= 0) exit
          rr(:, :, j) = 0.0_dp
          do i = 1, n
             rr(1:i, i, j) = q(1:i, i)
          end do
          call dorgqr(n, n, n, q, n, tau, work, lwork, info)
          if (info /= 0) exit
          ! a positive diagonal: the iteration then converges to fixed Q
          do i = 1, n
             if (rr(i, i, j) < 0.0_dp) then
                rr(i, i:, j) = -rr(i, i:, j)
                q(:, i) = -q(:, i)
             end if
          end do
       end do
       if (info /= 0) then
          info = -1
          return
       end if
       zq = matmul(transpose(q0), q)
       ! split after i when the columns 1..i of Z have left rows i+1..n
       split(0) = .true.; split(n) = .true.
       do i = 1, n - 1
          split(i) = maxval(abs(zq(i + 1:, 1:i))) <= split_tol
       end do
       if (converged(split)) exit
       q0 = q
    end do
    ! Each diagonal block of Z (R_m ... R_1), its product of triangular
    ! blocks scaled as it is formed (log scale kept apart).
    lo = 1
    do hi = 1, n
       if (.not. split(hi)) cycle
       nb = hi - lo + 1
       b = 0.0_dp
       do i = 1, nb
          b(i, i) = 1.0_dp
       end do
       logscale = 0.0_dp
       do j = 1, m
          b(1:nb, 1:nb) = matmul(rr(lo:hi, lo:hi, j), b(1:nb, 1:nb))
          s = maxval(abs(b(1:nb, 1:nb)))
          if (.not. (s > 0.0_dp .and. s <= huge(1.0_dp))) then
             info = -1
             return
          end if
          b(1:nb, 1:nb) = b(1:nb, 1:nb) / s
          logscale = logscale + log(s)
       end do
       b(1:nb, 1:nb) = matmul(zq(lo:hi, lo:hi), b(1:nb, 1:nb))
       call dgeev('N', 'N', nb, b, n, wr, wi, vdum, 1, vdum, 1, work, lwork, info)
       if (info /= 0) then
          info = -1
          return
       end if
       lam(lo:hi) = cmplx(wr(1:nb), wi(1:nb), dp) * exp(logscale)
       lo = hi + 1
    end do
  contains
    ! Every block of size 1, or 2 with a complex pair (a rotation that
    ! does not settle: equal moduli).
    logical function converged(sp)
      logical, intent(in) :: sp(0:)
      integer :: k, last
      converged = .true.
      last = 0
      do k = 1, size(sp) - 1
         if (.not. sp(k)) cycle
         if (k - last > 2) converged = .false.
         if (k - last == 2) converged = converged .and. rotation_block(last + 1)
         last = k
      end do
    end function converged
    logical function rotation_block(k)
      integer, intent(in) :: k
      real(dp) :: p(2, 2), tr, det
      integer :: jj
      p = zq(k:k + 1, k:k + 1)
      do jj = m, 1, -1
         p = matmul(p, rr(k:k + 1, k:k + 1, jj)) / max(maxval(abs(rr(k:k + 1, k:k + 1, jj))), tiny(1.0_dp))
      end do
      tr = p(1, 1) + p(2, 2)
      det = p(1, 1) * p(2, 2) - p(1, 2) * p(2, 1)
      rotation_block = tr**2 < 4.0_dp * det
    end function rotation_block
  end subroutine product_eigenvalues

end module floquet
