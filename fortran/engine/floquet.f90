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
! Jepson's method. Blocks that have not separated (multipliers of alike
! moduli, within spread_max, or any block after max_sweeps sweeps) get
! their eigenvalues from the block's product, formed: accurate, as their
! moduli are alike. The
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
  ! The largest ratio of moduli left inside one block: its formed product
  ! then loses at most log10(spread_max) digits of the smallest.
  real(dp), parameter :: spread_max = 100.0_dp

  public :: floquet_multipliers

contains

  ! The NDIM multipliers mu of the orbit u (node values, on col's mesh) at
  ! par, ordered as AUTO prints them: the one nearest 1 (the trivial one,
  ! exactly 1 for the exact orbit) first, the others by the distance of |mu|
  ! from 1, complex pairs together. info /= 0: a singular interval block
  ! (info > 0, the interval) or a dgeev failure (info < 0).
  !
  ! basis (ndim, ndim), optional: on entry an orthogonal start for the
  ! sweeps (the last call's, at a nearby orbit: the sweeps then converge
  ! at once), on exit the basis they converged to.
  subroutine floquet_multipliers(col, prob, u, par, icp, mu, info, basis)
    type(collocation_t), intent(in) :: col
    type(problem_t), intent(in) :: prob
    real(dp), intent(in) :: u(:,:), par(:)
    integer, intent(in) :: icp(:)
    complex(dp), intent(out) :: mu(:)
    integer, intent(out) :: info
    real(dp), intent(inout), optional :: basis(:,:)
    integer :: ndim, ncoll, n, j, k, i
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
       call solve_small(a, x, info)
       if (info /= 0) then
          info = j
          return
       end if
       maps(:, :, j) = x(n + 1:, :)
    end do
    call product_eigenvalues(maps, mu, info, basis)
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
  ! sequence a (n, n, m) by the periodic Schur iteration described above,
  ! from the basis q_start (n, n) if given (overwritten by the last sweep's);
  ! info = -1 if LAPACK fails or a pivot is not finite. The sweeps stop as
  ! soon as every block of Z that has not separated holds multipliers of
  ! alike moduli (within spread_max): its product, formed, then gives them
  ! to full relative accuracy, and sweeping on to split them (slowly, at the
  ! rate of their ratio) would change nothing.
  subroutine product_eigenvalues(a, lam, info, q_start)
    real(dp), intent(in) :: a(:,:,:)
    complex(dp), intent(out) :: lam(:)
    integer, intent(out) :: info
    real(dp), intent(inout), optional :: q_start(:,:)
    integer :: n, m, j, i, sweep
    real(dp) :: q0(size(a, 1), size(a, 1)), q(size(a, 1), size(a, 1)), zq(size(a, 1), size(a, 1))
    real(dp) :: rr(size(a, 1), size(a, 1), size(a, 3))
    logical :: split(0:size(a, 1)), alike
    n = size(a, 1); m = size(a, 3)
    info = 0
    if (present(q_start)) then
       q0 = q_start
    else
       q0 = 0.0_dp
       do i = 1, n
          q0(i, i) = 1.0_dp
       end do
    end if
    do sweep = 1, max_sweeps
       q = q0
       do j = 1, m
          q = matmul(a(:, :, j), q)
          call qr_positive(q, rr(:, :, j))
       end do
       zq = matmul(transpose(q0), q)
       ! split after i when the columns 1..i of Z have left rows i+1..n
       split(0) = .true.; split(n) = .true.
       do i = 1, n - 1
          split(i) = maxval(abs(zq(i + 1:, 1:i))) <= split_tol
       end do
       call block_eigenvalues(alike)
       if (info /= 0) return
       if (alike) exit
       q0 = q
    end do
    if (present(q_start)) q_start = q
  contains
    ! lam from each diagonal block of Z (R_m ... R_1), its product of
    ! triangular blocks scaled as it is formed (log scale kept apart);
    ! alike: every block's moduli within a factor spread_max.
    subroutine block_eigenvalues(alike)
      logical, intent(out) :: alike
      integer :: lo, hi, nb, jj, lwork
      real(dp) :: b(size(a, 1), size(a, 1)), wr(size(a, 1)), wi(size(a, 1)), vdum(1, 1)
      real(dp) :: work(64 * size(a, 1)), logscale, s, amax, amin
      lwork = size(work)
      alike = .true.
      lo = 1
      do hi = 1, n
         if (.not. split(hi)) cycle
         nb = hi - lo + 1
         if (nb == 1) then
            ! a 1x1 block: the product of its pivots, times Z_ii = +-1
            logscale = 0.0_dp
            do jj = 1, m
               s = rr(lo, lo, jj)
               if (.not. (s > 0.0_dp .and. s <= huge(1.0_dp))) then
                  info = -1
                  return
               end if
               logscale = logscale + log(s)
            end do
            lam(lo) = cmplx(zq(lo, lo) * exp(logscale), 0.0_dp, dp)
            lo = hi + 1
            cycle
         end if
         b = 0.0_dp
         do i = 1, nb
            b(i, i) = 1.0_dp
         end do
         logscale = 0.0_dp
         do jj = 1, m
            b(1:nb, 1:nb) = matmul(rr(lo:hi, lo:hi, jj), b(1:nb, 1:nb))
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
         amax = maxval(abs(lam(lo:hi))); amin = minval(abs(lam(lo:hi)))
         if (.not. (amin > 0.0_dp .and. amax <= spread_max * amin)) alike = .false.
         lo = hi + 1
      end do
    end subroutine block_eigenvalues
  end subroutine product_eigenvalues

  ! x = a^-1 x by Gaussian elimination with partial pivoting (a, x
  ! overwritten); info = 1 if a pivot is zero. (dgesv's call overhead is
  ! most of its cost at the interval's size, NCOL*NDIM.)
  subroutine solve_small(a, x, info)
    real(dp), intent(inout) :: a(:,:), x(:,:)
    integer, intent(out) :: info
    integer :: n, k, p, j
    real(dp) :: t
    n = size(a, 1)
    info = 0
    do k = 1, n
       p = k - 1 + maxloc(abs(a(k:n, k)), dim=1)
       if (a(p, k) == 0.0_dp) then
          info = 1
          return
       end if
       if (p /= k) then
          do j = k, n
             t = a(k, j); a(k, j) = a(p, j); a(p, j) = t
          end do
          do j = 1, size(x, 2)
             t = x(k, j); x(k, j) = x(p, j); x(p, j) = t
          end do
       end if
       a(k + 1:n, k) = a(k + 1:n, k) / a(k, k)
       do j = k + 1, n
          a(k + 1:n, j) = a(k + 1:n, j) - a(k + 1:n, k) * a(k, j)
       end do
       do j = 1, size(x, 2)
          x(k + 1:n, j) = x(k + 1:n, j) - a(k + 1:n, k) * x(k, j)
       end do
    end do
    do j = 1, size(x, 2)
       do k = n, 1, -1
          x(k, j) = x(k, j) / a(k, k)
          x(1:k - 1, j) = x(1:k - 1, j) - a(1:k - 1, k) * x(k, j)
       end do
    end do
  end subroutine solve_small

  ! The QR factorisation of the square q by Householder reflections, q
  ! overwritten by Q, r (upper triangular) with a nonnegative diagonal.
  ! (LAPACK's dgeqrf/dorgqr cost far more in call overhead at these sizes.)
  subroutine qr_positive(q, r)
    real(dp), intent(inout) :: q(:,:)
    real(dp), intent(out) :: r(:,:)
    integer :: n, k, i
    real(dp) :: v(size(q, 1), size(q, 1)), beta(size(q, 1)), alpha, nrm, w(size(q, 1))
    n = size(q, 1)
    r = q
    do k = 1, n
       nrm = norm2(r(k:n, k))
       v(k:n, k) = r(k:n, k)
       if (nrm == 0.0_dp) then
          beta(k) = 0.0_dp
          cycle
       end if
       alpha = -sign(nrm, r(k, k))
       v(k, k) = v(k, k) - alpha
       ! H = I - beta v v^T, v^T v = 2 nrm (nrm + |r_kk|)
       beta(k) = 1.0_dp / (nrm * (nrm + abs(r(k, k))))
       w(k:n) = beta(k) * matmul(v(k:n, k), r(k:n, k:n))
       do i = k, n
          r(k:n, i) = r(k:n, i) - v(k:n, k) * w(i)
       end do
       r(k + 1:n, k) = 0.0_dp
    end do
    ! Q = H_1 ... H_n, accumulated from the right end
    q = 0.0_dp
    do i = 1, n
       q(i, i) = 1.0_dp
    end do
    do k = n, 1, -1
       if (beta(k) == 0.0_dp) cycle
       w(k:n) = beta(k) * matmul(v(k:n, k), q(k:n, k:n))
       do i = k, n
          q(k:n, i) = q(k:n, i) - v(k:n, k) * w(i)
       end do
    end do
    ! a positive diagonal: the iteration then converges to fixed Q
    do i = 1, n
       if (r(i, i) < 0.0_dp) then
          r(i, i:) = -r(i, i:)
          q(:, i) = -q(:, i)
       end if
    end do
  end subroutine qr_positive

end module floquet
