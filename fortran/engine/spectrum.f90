! Spectrum of a problem's linearisation about a collocation solution.
!
! The linearisation (python/coathanger/symbolic/linear.py) is
!   E(lam) v' = L(lam) v,  Ba(lam) v(0) + Bb(lam) v(1) = 0,  int Q(lam) v = 0,
! polynomial in lam of degree <= 2, with coefficients from generated bind(c)
! routines evaluated at the solution. It is collocated on the solution's own
! mesh and NCOL (same nodes, same Gauss points as the statics), giving the
! pencil P(lam) = A0 + lam A1 + lam^2 A2 of order n = nz * nnodes.
!
! To keep P banded (so that P(sigma) factors by LAPACK's zgbtrf in O(n b^2)):
!  - an integral row becomes a component w' = Q(lam) v with w(0) = w(1) = 0;
!  - a boundary row coupling v(0) and v(1) uses carried copies c' = 0,
!    c(0) = v(0), so that it reads Ba c(1) + Bb v(1) = 0 at the right end.
! Unknowns node by node (v, w, c); rows: left conditions, collocation rows
! interval by interval, right conditions. These extra components add no
! eigenvalues (their equations do not contain lam in front of w or c).
!
! Eigenvalues nearest a shift sigma: shift-invert Arnoldi on the companion
! form (explicit restarts, full reorthogonalisation, no saved state), then
! Newton on P(lam) v = 0 for any Ritz pair whose backward error is not yet
! at rounding level. A dense QZ (dggev) of the companion pencil is the
! reference. Eigenvalues next to an accumulation point of the spectrum (a
! root of det E(lam): lam = -1/gamma with Kelvin-Voigt damping) are left out
! by both. docs/spectrum.md says why and what it costs.
module spectrum
  use coathanger_kinds, only: dp
  use iso_c_binding, only: c_int, c_double, c_intptr_t, c_funptr, c_f_procpointer
  use mesh, only: gauss_legendre, lagrange_basis
  use, intrinsic :: ieee_arithmetic, only: ieee_is_finite
  implicit none
  private

  ! At most this many distinct accumulation points are kept (an E(lam)
  ! whose roots vary along s gives one per Gauss point).
  integer, parameter :: max_acc = 64
  integer, parameter, public :: spec_ok = 0, spec_input = 3, spec_singular = 4, &
       spec_not_converged = 5, spec_lapack = 6

  abstract interface
     subroutine lin_ode_routine(ndim, u, npar, par, nlin, e, l) bind(c)
       import :: c_int, c_double
       integer(c_int), value :: ndim, npar, nlin
       real(c_double), intent(in) :: u(ndim), par(npar)
       real(c_double), intent(inout) :: e(nlin, nlin, 3), l(nlin, nlin, 3)
     end subroutine lin_ode_routine
     subroutine lin_bc_routine(ndim, u0, u1, npar, par, nlin, nbc, ba, bb) bind(c)
       import :: c_int, c_double
       integer(c_int), value :: ndim, npar, nlin, nbc
       real(c_double), intent(in) :: u0(ndim), u1(ndim), par(npar)
       real(c_double), intent(inout) :: ba(nbc, nlin, 3), bb(nbc, nlin, 3)
     end subroutine lin_bc_routine
     subroutine lin_ic_routine(ndim, u, npar, par, nlin, nq, q) bind(c)
       import :: c_int, c_double
       integer(c_int), value :: ndim, npar, nlin, nq
       real(c_double), intent(in) :: u(ndim), par(npar)
       real(c_double), intent(inout) :: q(nq, nlin, 3)
     end subroutine lin_ic_routine
  end interface

  ! A linearisation reached through its routines' addresses.
  type, public :: linear_problem_t
     integer :: ndim = 0, npar = 0, nlin = 0, nbc = 0, nq = 0
     procedure(lin_ode_routine), pointer, nopass :: ode => null()
     procedure(lin_bc_routine), pointer, nopass :: bc => null()
     procedure(lin_ic_routine), pointer, nopass :: ic => null()
  end type linear_problem_t

  ! The collocated pencil, each A_d in LAPACK band storage (rows kl+1..ldab).
  type, public :: pencil_t
     integer :: n = 0, nz = 0, nlin = 0, nnodes = 0, kl = 0, ku = 0, ldab = 0, degree = 0
     real(dp), allocatable :: a(:,:,:)     ! (ldab, n, 0:2)
     real(dp) :: anorm(0:2) = 0.0_dp      ! 1-norms of A0, A1, A2
     ! The nonzeros of each A_d as triplets, for products (A1, A2 are sparse
     ! inside the band: a banded product would mostly multiply zeros).
     integer :: nnz(0:2) = 0
     integer, allocatable :: nz_row(:,:), nz_col(:,:)   ! (max nnz, 0:2)
     ! Most terms in one row of P(lam) v (all degrees): fixes the rounding
     ! bound of a computed residual (backward_bound).
     integer :: row_terms = 0
     real(dp), allocatable :: nz_val(:,:)
     ! Accumulation points of the spectrum: the finite roots of det E(lam)
     ! at the Gauss points (Kelvin-Voigt damping: lam = -1/gamma). Eigenvalues
     ! with |lam - acc| < acc_radius |acc| are not resolved by any mesh and are
     ! left out (docs/spectrum.md, "Damping").
     integer :: nacc = 0
     complex(dp) :: acc(max_acc) = (0.0_dp, 0.0_dp)
  end type pencil_t

  ! Eigenvalues (sorted by distance to the shift), backward errors
  ! |P(lam)v| / ((|A0| + |lam||A1| + |lam|^2|A2|)|v|), optional vectors.
  type, public :: eigen_result_t
     integer :: status = spec_ok
     character(len=512) :: message = ''
     integer :: nfound = 0, nfactor = 0, nop = 0, nrestart = 0
     ! Ritz values left out as spurious: backward error above backward_bound
     ! even after Newton (not eigenvalues of P; e.g. a perturbed Jordan block).
     integer :: nrejected = 0
     complex(dp), allocatable :: rejected(:)  ! (nrejected)
     complex(dp), allocatable :: lambda(:)
     real(dp), allocatable :: backward(:)
     complex(dp), allocatable :: vec(:,:,:)   ! (nlin, nnodes, nfound)
  end type eigen_result_t

  integer, parameter, public :: verdict_undecided = 0, verdict_stable = 1, verdict_unstable = 2
  ! Poles of the rightmost search (check_rightmost).
  integer, parameter, public :: max_poles = 4

  ! Whether an eigenvalue lies right of the imaginary axis (Re lam >
  ! axis_tol max(1, |lam|)), from the reported ones and a search at poles
  ! on the positive real axis (check_rightmost). Unstable: one verified
  ! (backward error within backward_bound) is known. Stable: none right of
  ! the axis in the reported set's disc |lam - sigma| <= radius nor in the
  ! discs |lam - pole(j)| <= reach(j), every search converged and no value
  ! right of the axis was rejected as spurious. Undecided otherwise (why).
  type, public :: stability_check_t
     integer :: verdict = verdict_undecided
     character(len=256) :: why = ''
     ! The known eigenvalue of largest real part (reported or searched).
     logical :: have_rightmost = .false.
     complex(dp) :: rightmost = (0.0_dp, 0.0_dp)
     integer :: nright = 0          ! distinct verified eigenvalues right of the axis
     real(dp) :: radius = 0.0_dp    ! max |lam - sigma| over the reported set
     integer :: npoles = 0
     real(dp) :: pole(max_poles) = 0.0_dp, reach(max_poles) = 0.0_dp
     integer :: nrejected = 0, nfactor = 0, nop = 0
  end type stability_check_t

  ! A factored P(sigma).
  type :: band_lu_t
     complex(dp), allocatable :: ab(:,:)
     integer, allocatable :: ipiv(:)
  end type band_lu_t

  real(dp), parameter :: eps = epsilon(1.0_dp)
  ! rcond of P(sigma) below this: sigma is (numerically) an eigenvalue.
  real(dp), parameter :: rcond_singular = 100.0_dp * epsilon(1.0_dp)
  ! Ritz values whose |theta| is below this fraction of the largest are the
  ! infinite eigenvalues of the pencil (singular A2, or A1 for degree 1).
  real(dp), parameter :: theta_infinite = 1.0e-10_dp
  ! Backward error that needs no Newton refinement (each Newton step costs
  ! one more factorisation: Ritz pairs of a converged Arnoldi are already
  ! at 1e-16..1e-14).
  real(dp), parameter :: backward_ok = 1.0e-15_dp
  integer, parameter :: newton_max = 6, restart_max = 12
  ! The rightmost search (check_rightmost): poles p, 3 p, 9 p, 27 p, each
  ! searching the disc |lam - p| < 0.8 p (a sector |arg lam| < 53 degrees)
  ! with one Arnoldi cycle of 30 steps (an eigenvalue at the disc's edge
  ! shows to 0.8^30 = 1e-3), refining at most 8 candidates.
  real(dp), parameter :: pole_ratio = 3.0_dp, search_disc = 0.8_dp
  integer, parameter :: search_steps = 30, search_candidates = 8
  ! A Ritz value in the disc is a candidate when its relative Ritz residual
  ! is below this (0.8^30 = 1.2e-3 for an eigenvalue at the disc's edge).
  real(dp), parameter :: search_converging = 1.0e-2_dp
  ! Relative radius of the disc around an accumulation point whose
  ! eigenvalues are left out: |lam - acc| < acc_radius |acc|.
  real(dp), parameter :: acc_radius = 0.1_dp

  public :: linear_problem_from_addresses, assemble_pencil, eigs_shift_invert, eigs_dense
  public :: check_rightmost, backward_bound

contains

  subroutine linear_problem_from_addresses(lp, ode_addr, bc_addr, ic_addr, ndim, npar, nlin, nbc, nq)
    type(linear_problem_t), intent(out) :: lp
    integer(c_intptr_t), intent(in) :: ode_addr, bc_addr, ic_addr
    integer, intent(in) :: ndim, npar, nlin, nbc, nq
    type(c_funptr) :: fp
    lp%ndim = ndim; lp%npar = npar; lp%nlin = nlin; lp%nbc = nbc; lp%nq = nq
    fp = transfer(ode_addr, fp)
    call c_f_procpointer(fp, lp%ode)
    fp = transfer(bc_addr, fp)
    call c_f_procpointer(fp, lp%bc)
    fp = transfer(ic_addr, fp)
    call c_f_procpointer(fp, lp%ic)
  end subroutine linear_problem_from_addresses

  ! ------------------------------------------------------------- assembly

  subroutine assemble_pencil(lp, ntst, ncol, t, u, par, pen, status, message)
    type(linear_problem_t), intent(in) :: lp
    integer, intent(in) :: ntst, ncol
    real(dp), intent(in) :: t(ntst + 1), u(lp%ndim, ntst * ncol + 1), par(lp%npar)
    type(pencil_t), intent(out) :: pen
    integer, intent(out) :: status
    character(len=*), intent(inout) :: message
    integer :: nlin, nq, nbc, nc, nz, nnodes, nleft, nright, ncoup, r, m, mm, d, q, j, i, k, g
    integer :: row, row0, base, n
    logical :: at_left(lp%nbc), at_right(lp%nbc)
    real(dp) :: ba(lp%nbc, lp%nlin, 3), bb(lp%nbc, lp%nlin, 3)
    real(dp) :: e(lp%nlin, lp%nlin, 3), l(lp%nlin, lp%nlin, 3), qm(max(1, lp%nq), lp%nlin, 3)
    real(dp) :: eprev(lp%nlin, lp%nlin, 3)
    real(dp) :: zg(ncol), wg(ncol), phi(0:ncol, ncol), dphi(0:ncol, ncol), uc(lp%ndim), h, val

    status = spec_ok
    nlin = lp%nlin; nq = lp%nq; nbc = lp%nbc
    nnodes = ntst * ncol + 1
    ba = 0.0_dp; bb = 0.0_dp
    call lp%bc(lp%ndim, u(:, 1), u(:, nnodes), lp%npar, par, nlin, nbc, ba, bb)
    if (.not. (all(ieee_is_finite(ba)) .and. all(ieee_is_finite(bb)))) then
       status = spec_input
       message = 'the linearisation''s boundary coefficients are not finite at this solution'
       return
    end if
    do r = 1, nbc
       at_left(r) = any(ba(r, :, :) /= 0.0_dp)
       at_right(r) = any(bb(r, :, :) /= 0.0_dp)
       if (.not. (at_left(r) .or. at_right(r))) then
          status = spec_input
          write (message, '(a,i0,a)') 'boundary row ', r, ' of the linearisation is identically zero'
          return
       end if
    end do
    ncoup = count(at_left .and. at_right)
    nc = merge(nlin, 0, ncoup > 0)
    nz = nlin + nq + nc
    nleft = count(at_left .and. .not. at_right) + nq + nc
    nright = count(at_right .and. .not. at_left) + ncoup + nq
    n = nz * nnodes
    pen%n = n; pen%nz = nz; pen%nlin = nlin; pen%nnodes = nnodes
    pen%kl = max(nleft + ncol * nz - 1, nz - 1)
    pen%ku = max((ncol + 1) * nz - nleft - 1, nz - 1, nright - 1)
    pen%ldab = 2 * pen%kl + pen%ku + 1
    allocate (pen%a(pen%ldab, n, 0:2))
    pen%a = 0.0_dp

    ! Left conditions.
    row = 0
    do r = 1, nbc
       if (at_right(r)) cycle
       row = row + 1
       do d = 0, 2
          do m = 1, nlin
             call put(row, col(1, m), d, ba(r, m, d + 1))
          end do
       end do
    end do
    do q = 1, nq
       row = row + 1
       call put(row, col(1, nlin + q), 0, 1.0_dp)
    end do
    do m = 1, nc
       row = row + 1
       call put(row, col(1, nlin + nq + m), 0, 1.0_dp)
       call put(row, col(1, m), 0, -1.0_dp)
    end do

    ! Collocation at the Gauss points, scaled by h as the statics.
    call gauss_legendre(ncol, zg, wg)
    do i = 1, ncol
       call lagrange_basis(ncol, zg(i), phi(:, i), dphi(:, i))
    end do
    qm = 0.0_dp
    do j = 1, ntst
       h = t(j + 1) - t(j)
       base = (j - 1) * ncol
       do i = 1, ncol
          uc = matmul(u(:, base + 1:base + ncol + 1), phi(:, i))
          e = 0.0_dp; l = 0.0_dp
          call lp%ode(lp%ndim, uc, lp%npar, par, nlin, e, l)
          if (nq > 0) call lp%ic(lp%ndim, uc, lp%npar, par, nlin, nq, qm)
          if (.not. (all(ieee_is_finite(e)) .and. all(ieee_is_finite(l)) .and. all(ieee_is_finite(qm)))) then
             status = spec_input
             message = 'the linearisation''s coefficients are not finite at this solution'
             return
          end if
          if (j == 1 .and. i == 1) then
             call add_accumulation_points(nlin, e, pen)
          else if (any(e /= eprev)) then
             call add_accumulation_points(nlin, e, pen)
          end if
          eprev = e
          row0 = nleft + (base + i - 1) * nz
          do k = 0, ncol
             g = base + k + 1
             do d = 0, 2
                do mm = 1, nlin
                   do m = 1, nlin
                      val = e(m, mm, d + 1) * dphi(k, i) - h * l(m, mm, d + 1) * phi(k, i)
                      if (val /= 0.0_dp) call put(row0 + m, col(g, mm), d, val)
                   end do
                   do q = 1, nq
                      if (qm(q, mm, d + 1) /= 0.0_dp) &
                           call put(row0 + nlin + q, col(g, mm), d, -h * qm(q, mm, d + 1) * phi(k, i))
                   end do
                end do
             end do
             do q = 1, nq
                call put(row0 + nlin + q, col(g, nlin + q), 0, dphi(k, i))
             end do
             do m = 1, nc
                call put(row0 + nlin + nq + m, col(g, nlin + nq + m), 0, dphi(k, i))
             end do
          end do
       end do
    end do

    ! Right conditions.
    row = n - nright
    do r = 1, nbc
       if (.not. at_right(r)) cycle
       row = row + 1
       do d = 0, 2
          do m = 1, nlin
             call put(row, col(nnodes, m), d, bb(r, m, d + 1))
             if (at_left(r)) call put(row, col(nnodes, nlin + nq + m), d, ba(r, m, d + 1))
          end do
       end do
    end do
    do q = 1, nq
       row = row + 1
       call put(row, col(nnodes, nlin + q), 0, 1.0_dp)
    end do

    pen%degree = 0
    do d = 0, 2
       pen%anorm(d) = band_norm1(pen, d)
       if (pen%anorm(d) > 0.0_dp) pen%degree = d
       pen%nnz(d) = count(pen%a(pen%kl + 1:, :, d) /= 0.0_dp)
    end do
    allocate (pen%nz_row(maxval(pen%nnz), 0:2), pen%nz_col(maxval(pen%nnz), 0:2), &
         pen%nz_val(maxval(pen%nnz), 0:2))
    do d = 0, 2
       k = 0
       do j = 1, n
          do i = max(1, j - pen%ku), min(n, j + pen%kl)
             val = pen%a(pen%kl + pen%ku + 1 + i - j, j, d)
             if (val == 0.0_dp) cycle
             k = k + 1
             pen%nz_row(k, d) = i; pen%nz_col(k, d) = j; pen%nz_val(k, d) = val
          end do
       end do
    end do
    block
      integer :: terms(n)
      terms = 0
      do d = 0, 2
         do k = 1, pen%nnz(d)
            terms(pen%nz_row(k, d)) = terms(pen%nz_row(k, d)) + 1
         end do
      end do
      pen%row_terms = maxval(terms)
    end block
    if (pen%degree == 0) then
       status = spec_input
       message = 'the linearisation does not contain lambda: there is no eigenvalue problem'
    end if

  contains

    pure integer function col(node, comp)
      integer, intent(in) :: node, comp
      col = (node - 1) * nz + comp
    end function col

    subroutine put(ir, jc, deg, v)
      integer, intent(in) :: ir, jc, deg
      real(dp), intent(in) :: v
      pen%a(pen%kl + pen%ku + 1 + ir - jc, jc, deg) = pen%a(pen%kl + pen%ku + 1 + ir - jc, jc, deg) + v
    end subroutine put

  end subroutine assemble_pencil

  ! The finite roots of det(E0 + lam E1 + lam^2 E2) (QZ of the companion
  ! pencil, nlin or 2 nlin), added to pen%acc unless already there. Where
  ! E(lam) is singular the ODE loses its highest derivative: the continuous
  ! problem has essential spectrum there and the discrete eigenvalues of
  ! ever higher modes cluster at it.
  subroutine add_accumulation_points(nlin, e, pen)
    integer, intent(in) :: nlin
    real(dp), intent(in) :: e(nlin, nlin, 3)
    type(pencil_t), intent(inout) :: pen
    real(dp), allocatable :: a(:,:), b(:,:), ar(:), ai(:), be(:), work(:)
    real(dp) :: vl(1, 1), vr(1, 1), wq(1), scale
    complex(dp) :: z
    integer :: m, i, j, info, lwork
    if (all(e(:, :, 2:3) == 0.0_dp)) return
    if (all(e(:, :, 3) == 0.0_dp)) then
       m = nlin
       allocate (a(m, m), b(m, m))
       a = e(:, :, 1)
       b = -e(:, :, 2)
    else
       m = 2 * nlin
       allocate (a(m, m), b(m, m))
       a = 0.0_dp; b = 0.0_dp
       do i = 1, nlin
          a(i, nlin + i) = 1.0_dp
          b(i, i) = 1.0_dp
       end do
       a(nlin + 1:, 1:nlin) = -e(:, :, 1)
       a(nlin + 1:, nlin + 1:) = -e(:, :, 2)
       b(nlin + 1:, nlin + 1:) = e(:, :, 3)
    end if
    allocate (ar(m), ai(m), be(m))
    call dggev('N', 'N', m, a, m, b, m, ar, ai, be, vl, 1, vr, 1, wq, -1, info)
    lwork = int(wq(1))
    allocate (work(lwork))
    call dggev('N', 'N', m, a, m, b, m, ar, ai, be, vl, 1, vr, 1, work, lwork, info)
    if (info /= 0) return   ! no accumulation points known: nothing is left out
    do i = 1, m
       scale = max(abs(ar(i)), abs(ai(i)))
       if (.not. (abs(be(i)) > 1.0e3_dp * eps * scale .and. be(i) /= 0.0_dp)) cycle
       z = cmplx(ar(i), ai(i), dp) / be(i)
       if (any([(abs(z - pen%acc(j)) <= 1.0e-8_dp * max(1.0_dp, abs(z)), j = 1, pen%nacc)])) cycle
       if (pen%nacc == max_acc) return
       pen%nacc = pen%nacc + 1
       pen%acc(pen%nacc) = z
    end do
  end subroutine add_accumulation_points

  ! lam lies in the disc left out around an accumulation point.
  pure logical function near_accumulation(pen, lam)
    type(pencil_t), intent(in) :: pen
    complex(dp), intent(in) :: lam
    integer :: j
    near_accumulation = .false.
    do j = 1, pen%nacc
       if (abs(lam - pen%acc(j)) < acc_radius * abs(pen%acc(j))) near_accumulation = .true.
    end do
  end function near_accumulation

  pure real(dp) function band_norm1(pen, d) result(s)
    type(pencil_t), intent(in) :: pen
    integer, intent(in) :: d
    integer :: j
    s = 0.0_dp
    do j = 1, pen%n
       s = max(s, sum(abs(pen%a(pen%kl + 1:pen%ldab, j, d))))
    end do
  end function band_norm1

  ! y = A_d x (real coefficients, complex vectors), from the triplets.
  pure subroutine band_matvec(pen, d, x, y)
    type(pencil_t), intent(in) :: pen
    integer, intent(in) :: d
    complex(dp), intent(in) :: x(pen%n)
    complex(dp), intent(out) :: y(pen%n)
    integer :: k
    y = (0.0_dp, 0.0_dp)
    do k = 1, pen%nnz(d)
       y(pen%nz_row(k, d)) = y(pen%nz_row(k, d)) + pen%nz_val(k, d) * x(pen%nz_col(k, d))
    end do
  end subroutine band_matvec

  ! r = P(lam) x
  pure subroutine apply_pencil(pen, lam, x, r)
    type(pencil_t), intent(in) :: pen
    complex(dp), intent(in) :: lam, x(pen%n)
    complex(dp), intent(out) :: r(pen%n)
    complex(dp) :: y(pen%n)
    integer :: d
    call band_matvec(pen, 0, x, r)
    do d = 1, pen%degree
       call band_matvec(pen, d, x, y)
       r = r + lam**d * y
    end do
  end subroutine apply_pencil

  real(dp) function backward_error(pen, lam, x) result(eta)
    type(pencil_t), intent(in) :: pen
    complex(dp), intent(in) :: lam, x(pen%n)
    complex(dp) :: r(pen%n)
    real(dp) :: scale
    call apply_pencil(pen, lam, x, r)
    scale = (pen%anorm(0) + abs(lam) * pen%anorm(1) + abs(lam)**2 * pen%anorm(2)) * sum(abs(x))
    eta = sum(abs(r)) / max(scale, tiny(1.0_dp))
  end function backward_error

  ! LU of P(lam); status spec_singular when lam is numerically an eigenvalue.
  subroutine factor_at(pen, lam, lu, status, rcond)
    type(pencil_t), intent(in) :: pen
    complex(dp), intent(in) :: lam
    type(band_lu_t), intent(inout) :: lu
    integer, intent(out) :: status
    real(dp), intent(out) :: rcond
    integer :: info, j, lo
    real(dp) :: anorm
    complex(dp), allocatable :: work(:)
    real(dp), allocatable :: rwork(:)
    if (.not. allocated(lu%ab)) allocate (lu%ab(pen%ldab, pen%n), lu%ipiv(pen%n))
    lo = pen%kl + 1
    lu%ab = (0.0_dp, 0.0_dp)
    lu%ab(lo:, :) = pen%a(lo:, :, 0)
    if (pen%degree >= 1) lu%ab(lo:, :) = lu%ab(lo:, :) + lam * pen%a(lo:, :, 1)
    if (pen%degree >= 2) lu%ab(lo:, :) = lu%ab(lo:, :) + lam**2 * pen%a(lo:, :, 2)
    anorm = 0.0_dp
    do j = 1, pen%n
       anorm = max(anorm, sum(abs(lu%ab(lo:, j))))
    end do
    status = spec_ok
    rcond = 0.0_dp
    call zgbtrf(pen%n, pen%n, pen%kl, pen%ku, lu%ab, pen%ldab, lu%ipiv, info)
    if (info > 0) then
       status = spec_singular   ! exact zero pivot; rcond stays 0
       return
    end if
    allocate (work(2 * pen%n), rwork(pen%n))
    call zgbcon('1', pen%n, pen%kl, pen%ku, lu%ab, pen%ldab, lu%ipiv, anorm, rcond, work, rwork, info)
    if (rcond < rcond_singular) status = spec_singular
  end subroutine factor_at

  subroutine solve_lu(pen, lu, x)
    type(pencil_t), intent(in) :: pen
    type(band_lu_t), intent(in) :: lu
    complex(dp), intent(inout) :: x(pen%n)
    integer :: info
    call zgbtrs('N', pen%n, pen%kl, pen%ku, 1, lu%ab, pen%ldab, lu%ipiv, x, pen%n, info)
  end subroutine solve_lu

  ! y = (shift-invert companion operator) x; theta = 1/(lam - sigma).
  subroutine apply_operator(pen, lu, sigma, x, y)
    type(pencil_t), intent(in) :: pen
    type(band_lu_t), intent(in) :: lu
    complex(dp), intent(in) :: sigma, x(:)
    complex(dp), intent(out) :: y(:)
    complex(dp) :: r(pen%n), s(pen%n)
    integer :: n
    n = pen%n
    if (pen%degree == 1) then
       call band_matvec(pen, 1, x(1:n), r)
       call solve_lu(pen, lu, r)
       y(1:n) = -r
    else
       ! -P(sigma) y1 = A1 x1 + A2 (x2 + sigma x1);  y2 = x1 + sigma y1
       call band_matvec(pen, 1, x(1:n), r)
       call band_matvec(pen, 2, x(n + 1:2 * n) + sigma * x(1:n), s)
       r = -(r + s)
       call solve_lu(pen, lu, r)
       y(1:n) = r
       y(n + 1:2 * n) = x(1:n) + sigma * r
    end if
  end subroutine apply_operator

  ! ------------------------------------------------ shift-invert Arnoldi

  ! One Arnoldi cycle of m steps on the shift-invert operator from v(:, 1)
  ! (classical Gram-Schmidt twice: full reorthogonalisation), then the Ritz
  ! pairs (theta, y) of H(1:jm, 1:jm) and their residual estimates; jm < m
  ! at a breakdown (an invariant subspace: the Ritz values are exact).
  ! info: zgeev's.
  subroutine arnoldi_ritz(pen, lu, sigma, m, v, hm, jm, breakdown, theta, y, ritzres, nop_count, info)
    type(pencil_t), intent(in) :: pen
    type(band_lu_t), intent(in) :: lu
    complex(dp), intent(in) :: sigma
    integer, intent(in) :: m
    complex(dp), intent(inout) :: v(:,:), hm(:,:)
    integer, intent(out) :: jm, info
    logical, intent(out) :: breakdown
    complex(dp), allocatable, intent(out) :: theta(:), y(:,:)
    real(dp), allocatable, intent(out) :: ritzres(:)
    integer, intent(inout) :: nop_count
    complex(dp), allocatable :: w(:), c(:), hs(:,:), work(:)
    complex(dp) :: vl(1, 1)
    real(dp), allocatable :: rwork(:)
    real(dp) :: beta
    integer :: nop, j, k, i
    nop = size(v, 1)
    allocate (w(nop), c(m))
    hm = (0.0_dp, 0.0_dp)
    breakdown = .false.
    jm = m
    do j = 1, m
       call apply_operator(pen, lu, sigma, v(:, j), w)
       nop_count = nop_count + 1
       do k = 1, 2
          call zgemv('C', nop, j, (1.0_dp, 0.0_dp), v, nop, w, 1, (0.0_dp, 0.0_dp), c, 1)
          call zgemv('N', nop, j, (-1.0_dp, 0.0_dp), v, nop, c, 1, (1.0_dp, 0.0_dp), w, 1)
          hm(1:j, j) = hm(1:j, j) + c(1:j)
       end do
       beta = norm2c(w)
       hm(j + 1, j) = beta
       if (beta <= 1.0e-14_dp * maxval(abs(hm(1:j, j)))) then
          breakdown = .true.
          jm = j
          exit
       end if
       v(:, j + 1) = w / beta
    end do
    allocate (theta(jm), y(jm, jm), hs(jm, jm), rwork(2 * jm), work(4 * jm), ritzres(jm))
    hs = hm(1:jm, 1:jm)
    call zgeev('N', 'V', jm, hs, jm, theta, vl, 1, y, jm, work, 4 * jm, rwork, info)
    if (info /= 0) return
    do i = 1, jm
       ritzres(i) = merge(0.0_dp, abs(hm(jm + 1, jm)) * abs(y(jm, i)), breakdown)
    end do
  end subroutine arnoldi_ritz

  ! refine: Newton on every Ritz pair whose backward error exceeds backward_ok
  ! (one factorisation per step; without it a converged Ritz value is good to
  ! about tol * |lam - sigma| * its condition number).
  subroutine eigs_shift_invert(pen, nwant, sigma, want_vectors, tol, refine, res)
    type(pencil_t), intent(in) :: pen
    integer, intent(in) :: nwant
    complex(dp), intent(in) :: sigma
    logical, intent(in) :: want_vectors, refine
    real(dp), intent(in) :: tol
    type(eigen_result_t), intent(inout) :: res
    type(band_lu_t) :: lu
    integer :: nop, m, mmax, i, k, st, nconv, ngood, info, jm, irestart
    complex(dp), allocatable :: v(:,:), hm(:,:), theta(:), y(:,:), z(:)
    complex(dp), allocatable :: x(:,:), lam(:), ritz(:), ritz_x(:,:)
    real(dp), allocatable :: ritzres(:), eta(:), ritz_eta(:)
    integer, allocatable :: order(:), sel(:)
    real(dp) :: rcond, thmax, eta_max
    logical :: breakdown
    logical, allocatable :: keep(:)
    integer :: nk

    nop = pen%n * pen%degree
    if (nwant > nop) then
       res%status = spec_input
       write (res%message, '(a,i0,a,i0)') 'count = ', nwant, ' exceeds the order of the problem, ', nop
       return
    end if
    call factor_at(pen, sigma, lu, st, rcond)
    res%nfactor = res%nfactor + 1
    if (st /= spec_ok) then
       res%status = spec_singular
       write (res%message, '(a,es10.3,a,es10.3,a,es9.2,a)') 'the operator is singular at the shift (', &
            real(sigma), ', ', aimag(sigma), '), rcond = ', rcond, &
            ': the shift is an eigenvalue; choose another shift'
       return
    end if

    ! Krylov dimension: room for close and double eigenvalues without
    ! restarting (a restart starts the space afresh).
    mmax = min(nop, max(4 * nwant + 40, 80))
    m = min(nop, max(3 * nwant + 20, 50))
    allocate (v(nop, mmax + 1), hm(mmax + 1, mmax), z(nop))
    call start_vector(v(:, 1))

    do irestart = 0, restart_max
       res%nrestart = irestart
       call arnoldi_ritz(pen, lu, sigma, m, v, hm, jm, breakdown, theta, y, ritzres, res%nop, info)
       if (info /= 0) then
          res%status = spec_lapack
          write (res%message, '(a,i0)') 'zgeev failed on the Arnoldi matrix, info = ', info
          return
       end if
       if (allocated(order)) deallocate (order, sel)
       allocate (order(jm), sel(jm))
       thmax = maxval(abs(theta))
       call sort_desc(abs(theta), order)
       ngood = 0
       nconv = 0
       do i = 1, jm
          k = order(i)
          if (abs(theta(k)) <= theta_infinite * thmax) exit
          if (near_accumulation(pen, sigma + 1.0_dp / theta(k))) cycle
          ngood = ngood + 1
          sel(ngood) = k
          if (ritzres(k) <= tol * abs(theta(k))) nconv = nconv + 1
          if (ngood == nwant) exit
       end do
       if (nconv == ngood .and. (ngood == nwant .or. breakdown .or. jm == nop)) exit
       if (irestart == restart_max) then
          res%status = spec_not_converged
          write (res%message, '(a,i0,a,i0,a,i0,a)') 'shift-invert Arnoldi: ', nconv, ' of ', nwant, &
               ' eigenvalues converged after ', restart_max, ' restarts'
          return
       end if
       ! Explicit restart: the sum of the wanted Ritz vectors, in a larger space.
       z = (0.0_dp, 0.0_dp)
       do i = 1, ngood
          z = z + matmul(v(:, 1:jm), y(:, sel(i)))
       end do
       v(:, 1) = z / norm2c(z)
          m = min(mmax, nop, m + max(15, nwant))
    end do

    ! Ritz vectors, then Newton on P(lam) v = 0 where still needed.
    allocate (lam(ngood), eta(ngood), x(pen%n, ngood), keep(ngood), ritz(ngood), &
         ritz_eta(ngood), ritz_x(pen%n, ngood))
    eta_max = backward_bound(pen)
    do i = 1, ngood
       k = sel(i)
       z = matmul(v(:, 1:jm), y(:, k))
       lam(i) = sigma + 1.0_dp / theta(k)
       x(:, i) = z(1:pen%n)
       if (norm2c(x(:, i)) <= 1.0e-8_dp * norm2c(z)) x(:, i) = z(pen%n + 1:2 * pen%n)
       x(:, i) = x(:, i) / norm2c(x(:, i))
       eta(i) = backward_error(pen, lam(i), x(:, i))
       ritz(i) = lam(i); ritz_eta(i) = eta(i); ritz_x(:, i) = x(:, i)
       if (eta(i) > eta_max .or. (refine .and. eta(i) > backward_ok)) &
            call newton_refine(pen, lam(i), x(:, i), eta(i), res%nfactor)
    end do
    ! Newton that ends nearer another Ritz value found that one, not this one:
    ! the Ritz pair stands as computed, judged by its own backward error
    ! (two close eigenvalues, e.g. a pair +-a splitting from a double 0,
    ! are ill-conditioned: Newton from either may cross to the other while
    ! both Ritz pairs are eigenpairs within rounding).
    do i = 1, ngood
       if (minloc(abs(ritz - lam(i)), 1) /= i) then
          lam(i) = ritz(i); eta(i) = ritz_eta(i); x(:, i) = ritz_x(:, i)
       end if
    end do
    ! Spurious Ritz values: no eigenpair of P within the rounding of its residual.
    keep = eta <= eta_max
    res%nrejected = count(.not. keep)
    res%rejected = pack(lam, .not. keep)
    nk = count(keep)
    lam(1:nk) = pack(lam, keep)
    eta(1:nk) = pack(eta, keep)
    call store_result(pen, nk, lam(1:nk), eta(1:nk), x(:, pack([(i, i = 1, ngood)], keep)), sigma, &
         want_vectors, res)
  end subroutine eigs_shift_invert

  ! Newton on the nonlinear eigenproblem: u = P(lam)^-1 P'(lam) v,
  ! lam <- lam - (c^H v)/(c^H u), v <- u/|u|, with c the first v.
  subroutine newton_refine(pen, lam, x, eta, nfactor)
    type(pencil_t), intent(in) :: pen
    complex(dp), intent(inout) :: lam, x(pen%n)
    real(dp), intent(inout) :: eta
    integer, intent(inout) :: nfactor
    type(band_lu_t) :: lu
    complex(dp) :: c(pen%n), uu(pen%n), t1(pen%n), dlam, lam_new
    real(dp) :: rcond, eta_new
    integer :: it, st
    c = x
    do it = 1, newton_max
       call factor_at(pen, lam, lu, st, rcond)
       nfactor = nfactor + 1
       ! Near-singular P(lam) is what Newton wants; only an exact zero pivot stops it.
       if (st /= spec_ok .and. rcond == 0.0_dp) return
       call band_matvec(pen, 1, x, uu)
       if (pen%degree == 2) then
          call band_matvec(pen, 2, x, t1)
          uu = uu + 2.0_dp * lam * t1
       end if
       call solve_lu(pen, lu, uu)
       dlam = dot_product(c, x) / dot_product(c, uu)
       lam_new = lam - dlam
       uu = uu / norm2c(uu)
       eta_new = backward_error(pen, lam_new, uu)
       if (.not. (eta_new < eta)) return   ! no further progress: keep the better pair
       lam = lam_new; x = uu; eta = eta_new
       if (eta <= backward_ok .or. abs(dlam) <= 4.0_dp * eps * abs(lam)) return
    end do
  end subroutine newton_refine

  ! Largest backward error (backward_error's measure) that an eigenpair of
  ! P can show once computed: evaluating a row of P(lam) v in floating point
  ! errs by at most gamma_k (|A0| + |lam||A1| + |lam|^2|A2|)|v|, k the terms
  ! in the row plus the two products by lam; doubled for complex products
  ! and doubled again for the error of the pair itself (Newton leaves it at
  ! rounding level: 1e-18..1e-15 on the toys and the rod).
  pure real(dp) function backward_bound(pen) result(eta_max)
    type(pencil_t), intent(in) :: pen
    real(dp) :: k
    k = real(pen%row_terms + 2, dp)
    eta_max = 4.0_dp * k * eps / (1.0_dp - k * eps)
  end function backward_bound

  ! Relative condition number of a simple eigenvalue lam of P (Tisseur's
  ! (sum |lam|^d |A_d|) |x| |y| / (|lam| |y^H P'(lam) x|)), with the right and
  ! left null vectors x, y from two steps of inverse iteration on P(lam):
  ! |error of lam| <= cond |lam| eta to first order, eta the backward error.
  ! huge() when P(lam) has an exact zero pivot or y^H P' x vanishes.
  real(dp) function eigen_condition(pen, lam, nfactor) result(cond)
    type(pencil_t), intent(in) :: pen
    complex(dp), intent(in) :: lam
    integer, intent(inout) :: nfactor
    type(band_lu_t) :: lu
    complex(dp) :: x(pen%n), y(pen%n), t1(pen%n), d
    real(dp) :: rcond
    integer :: it, st, info
    cond = huge(1.0_dp)
    call factor_at(pen, lam, lu, st, rcond)
    nfactor = nfactor + 1
    if (st /= spec_ok .and. rcond == 0.0_dp) return
    call start_vector(x)
    y = x
    do it = 1, 2
       call solve_lu(pen, lu, x)
       x = x / norm2c(x)
       call zgbtrs('C', pen%n, pen%kl, pen%ku, 1, lu%ab, pen%ldab, lu%ipiv, y, pen%n, info)
       y = y / norm2c(y)
    end do
    call band_matvec(pen, 1, x, t1)
    d = dot_product(y, t1)
    if (pen%degree == 2) then
       call band_matvec(pen, 2, x, t1)
       d = d + 2.0_dp * lam * dot_product(y, t1)
    end if
    if (abs(d) * abs(lam) == 0.0_dp) return
    cond = (pen%anorm(0) + abs(lam) * pen%anorm(1) + abs(lam)**2 * pen%anorm(2)) / (abs(lam) * abs(d))
  end function eigen_condition

  ! Is any eigenvalue right of the imaginary axis, beyond those of res (the
  ! nearest sigma)? A rightmost search at real poles p_j = max(1, radius)
  ! pole_ratio^(j-1): shift-invert maps lam to theta = 1/(lam - p); every
  ! eigenvalue on or left of the axis has |lam - p| >= p, so one in the disc
  ! |lam - p| < search_disc p is the dominant eigenvalue of the operator and
  ! shows in one Arnoldi cycle of search_steps (its Ritz value converges as
  ! search_disc^k; the Cayley transform (lam + p)/(lam - p) = 1 + 2 p theta
  ! reads the same spaces). A converging Ritz value in that disc is a
  ! candidate: Newton from its Ritz vector, then kept only if its backward
  ! error is within backward_bound and its error bound (condition number)
  ! keeps it right of the axis. A candidate failing the residual test ends
  ! the search (the factorisation at that pole is not accurate): the discs
  ! checked are pole(1:npoles), reach(1:npoles). axis_tol: relative
  ! tolerance of "right of the axis".
  subroutine check_rightmost(pen, sigma, res, axis_tol, chk)
    type(pencil_t), intent(in) :: pen
    complex(dp), intent(in) :: sigma
    type(eigen_result_t), intent(in) :: res
    real(dp), intent(in) :: axis_tol
    type(stability_check_t), intent(out) :: chk
    type(band_lu_t) :: lu
    complex(dp), allocatable :: v(:,:), hm(:,:), theta(:), y(:,:), z(:), x(:)
    real(dp), allocatable :: ritzres(:)
    integer, allocatable :: order(:)
    complex(dp) :: right(max(1, res%nfound) + max_poles * search_candidates), lam, pole
    real(dp) :: p, eta_max, err, rcond, eta, thmax
    integer :: i, j, k, nop, m, jm, st, info, ncand
    logical :: polluted, unresolved, breakdown, inaccurate

    polluted = .false.
    inaccurate = .false.
    unresolved = .false.
    eta_max = backward_bound(pen)
    nop = pen%n * pen%degree
    chk%nrejected = res%nrejected
    if (res%nrejected > 0) polluted = any(is_right(res%rejected))
    if (res%nfound > 0) chk%radius = maxval(abs(res%lambda(1:res%nfound) - sigma))
    do i = 1, res%nfound
       call consider(res%lambda(i))
    end do
    m = min(nop, search_steps)
    allocate (v(nop, m + 1), hm(m + 1, m), z(nop), x(pen%n))
    p = max(1.0_dp, chk%radius)
    do j = 1, max_poles
       ! Only an exact zero pivot stops shift-invert: a small rcond at a large
       ! pole is the scaling of lam^2 A2 (A2 singular), not an eigenvalue.
       call factor_at(pen, cmplx(p, 0.0_dp, dp), lu, st, rcond)
       chk%nfactor = chk%nfactor + 1
       if (st /= spec_ok .and. rcond == 0.0_dp) then   ! an eigenvalue at the pole: the nearest to one beside it
          p = 1.01_dp * p
          call factor_at(pen, cmplx(p, 0.0_dp, dp), lu, st, rcond)
          chk%nfactor = chk%nfactor + 1
       end if
       if (st /= spec_ok .and. rcond == 0.0_dp) then
          write (chk%why, '(a,es10.3,a)') 'the rightmost search: P is singular at the poles near ', p, &
               ' (an eigenvalue there is not resolved)'
          unresolved = .true.
          exit
       end if
       pole = cmplx(p, 0.0_dp, dp)
       call start_vector(v(:, 1))
       call arnoldi_ritz(pen, lu, pole, m, v, hm, jm, breakdown, theta, y, ritzres, chk%nop, info)
       if (info /= 0) then
          chk%why = 'the rightmost search: zgeev failed on the Arnoldi matrix'
          unresolved = .true.
          exit
       end if
       if (allocated(order)) deallocate (order)
       allocate (order(jm))
       call sort_desc(abs(theta), order)
       thmax = maxval(abs(theta))
       ncand = 0
       do k = 1, jm
          i = order(k)
          if (abs(theta(i)) <= theta_infinite * thmax) exit
          lam = pole + 1.0_dp / theta(i)
          if (near_accumulation(pen, lam)) cycle
          ! Outside the disc a Ritz value of one cycle says nothing; inside it,
          ! one that is not converging (an eigenvalue there would dominate and
          ! converge as search_disc^k) is the non-normal operator's field of
          ! values, not an eigenvalue.
          if (.not. abs(lam - pole) < search_disc * p) exit
          if (ritzres(i) > search_converging * abs(theta(i))) cycle
          ncand = ncand + 1
          if (ncand > search_candidates) then
             write (chk%why, '(a,i0,a,es10.3)') 'the rightmost search: more than ', search_candidates, &
                  ' candidates right of the axis near the pole ', p
             unresolved = .true.
             exit
          end if
          z = matmul(v(:, 1:jm), y(:, i))
          x = z(1:pen%n)
          if (norm2c(x) <= 1.0e-8_dp * norm2c(z)) x = z(pen%n + 1:nop)
          x = x / norm2c(x)
          eta = backward_error(pen, lam, x)
          call newton_refine(pen, lam, x, eta, chk%nfactor)
          if (eta > eta_max) then
             ! A converging Ritz value that is no eigenvalue of P: the operator
             ! at this pole is not accurate (P(p) ~ p^2 A2 grows ill-conditioned),
             ! so this disc is not checked and the search ends here.
             chk%nrejected = chk%nrejected + 1
             inaccurate = .true.
             exit
          end if
          call consider(lam)
       end do
       if (inaccurate) exit
       chk%npoles = j
       chk%pole(j) = p
       chk%reach(j) = search_disc * p
       p = pole_ratio * p
    end do

    if (chk%nright > 0) then
       chk%verdict = verdict_unstable
    else if (polluted) then
       chk%verdict = verdict_undecided
       chk%why = 'Ritz values right of the axis were rejected as spurious (backward error above the '// &
            'rounding bound): the Krylov spaces are polluted'
    else if (unresolved) then
       chk%verdict = verdict_undecided
    else
       chk%verdict = verdict_stable
    end if

  contains

    elemental logical function is_right(w)
      complex(dp), intent(in) :: w
      is_right = real(w) > axis_tol * max(1.0_dp, abs(w))
    end function is_right

    subroutine consider(w)
      complex(dp), intent(in) :: w
      if (is_right(w)) then
         if (chk%nright > 0) then
            if (any(abs(right(1:chk%nright) - w) <= 1.0e-8_dp * max(1.0_dp, abs(w)))) return
         end if
         ! Right of the axis only if it stays there within its error bound.
         err = eigen_condition(pen, w, chk%nfactor) * abs(w) * eta_max
         if (.not. real(w) - err > axis_tol * max(1.0_dp, abs(w))) then
            if (.not. unresolved) write (chk%why, '(a,es11.4,a,es11.4,a,es9.2,a)') &
                 'an eigenvalue right of the axis is not resolved: lambda = ', real(w), ' + ', aimag(w), &
                 'i with an error bound ', err, ' (condition number times the rounding bound)'
            unresolved = .true.
            return
         end if
         chk%nright = chk%nright + 1
         right(chk%nright) = w
      end if
      if (.not. chk%have_rightmost .or. real(w) > real(chk%rightmost)) then
         chk%rightmost = w
         chk%have_rightmost = .true.
      end if
    end subroutine consider

  end subroutine check_rightmost

  ! ------------------------------------------------------ dense reference

  subroutine eigs_dense(pen, nwant, sigma, want_vectors, res)
    type(pencil_t), intent(in) :: pen
    integer, intent(in) :: nwant
    complex(dp), intent(in) :: sigma
    logical, intent(in) :: want_vectors
    type(eigen_result_t), intent(inout) :: res
    real(dp), allocatable :: a(:,:), b(:,:), ar(:), ai(:), be(:), vr(:,:), work(:), dist(:), eta(:)
    real(dp) :: vl(1, 1), wq(1), scale
    complex(dp), allocatable :: lam(:), x(:,:), z(:)
    integer, allocatable :: order(:)
    integer :: n, nop, i, j, info, lwork, nfin, k, off
    logical, allocatable :: finite(:)
    character :: jobvr

    n = pen%n
    nop = n * pen%degree
    if (nwant > nop) then
       res%status = spec_input
       write (res%message, '(a,i0,a,i0)') 'count = ', nwant, ' exceeds the order of the problem, ', nop
       return
    end if
    allocate (a(nop, nop), b(nop, nop), ar(nop), ai(nop), be(nop), vr(nop, nop))
    call dense_of(pen, 0, a(1:n, 1:n))
    if (pen%degree == 1) then
       a = -a
       call dense_of(pen, 1, b)
    else
       ! [[0, I], [-A0, -A1]] z = lam [[I, 0], [0, A2]] z
       a(n + 1:, 1:n) = -a(1:n, 1:n)
       a(1:n, :) = 0.0_dp
       call dense_of(pen, 1, a(n + 1:, n + 1:))
       a(n + 1:, n + 1:) = -a(n + 1:, n + 1:)
       b = 0.0_dp
       do i = 1, n
          a(i, n + i) = 1.0_dp
          b(i, i) = 1.0_dp
       end do
       call dense_of(pen, 2, b(n + 1:, n + 1:))
    end if
    ! Vectors are needed for the backward errors; the cost is in the QZ.
    jobvr = 'V'
    call dggev('N', jobvr, nop, a, nop, b, nop, ar, ai, be, vl, 1, vr, nop, wq, -1, info)
    lwork = int(wq(1))
    allocate (work(lwork))
    call dggev('N', jobvr, nop, a, nop, b, nop, ar, ai, be, vl, 1, vr, nop, work, lwork, info)
    res%nfactor = res%nfactor + 1
    if (info /= 0) then
       res%status = spec_lapack
       write (res%message, '(a,i0)') 'dggev failed on the companion pencil, info = ', info
       return
    end if
    allocate (finite(nop), dist(nop), order(nop))
    do i = 1, nop
       scale = max(abs(ar(i)), abs(ai(i)))
       finite(i) = abs(be(i)) > 1.0e3_dp * eps * scale .and. be(i) /= 0.0_dp
       ! the Arnoldi's rule: no eigenvalue next to an accumulation point
       if (finite(i)) finite(i) = .not. near_accumulation(pen, cmplx(ar(i), ai(i), dp) / be(i))
       if (finite(i)) then
          dist(i) = abs(cmplx(ar(i), ai(i), dp) / be(i) - sigma)
       else
          dist(i) = huge(1.0_dp)
       end if
    end do
    nfin = count(finite)
    call sort_desc(-dist, order)
    k = min(nwant, nfin)
    allocate (lam(k), eta(k), x(n, k), z(nop))
    do j = 1, k
       i = order(j)
       lam(j) = cmplx(ar(i), ai(i), dp) / be(i)
       ! dggev stores a complex pair in columns (re, im) of its first member.
       if (ai(i) == 0.0_dp) then
          z = cmplx(vr(:, i), 0.0_dp, dp)
       else if (ai(i) > 0.0_dp) then
          z = cmplx(vr(:, i), vr(:, i + 1), dp)
       else
          z = cmplx(vr(:, i - 1), -vr(:, i), dp)
       end if
       off = 0
       if (norm2c(z(1:n)) <= 1.0e-8_dp * norm2c(z)) off = n
       x(:, j) = z(off + 1:off + n) / norm2c(z(off + 1:off + n))
       eta(j) = backward_error(pen, lam(j), x(:, j))
    end do
    call store_result(pen, k, lam, eta, x, sigma, want_vectors, res)
  end subroutine eigs_dense

  subroutine dense_of(pen, d, a)
    type(pencil_t), intent(in) :: pen
    integer, intent(in) :: d
    real(dp), intent(out) :: a(pen%n, pen%n)
    integer :: i, j, off
    a = 0.0_dp
    off = pen%kl + pen%ku + 1
    do j = 1, pen%n
       do i = max(1, j - pen%ku), min(pen%n, j + pen%kl)
          a(i, j) = pen%a(off + i - j, j, d)
       end do
    end do
  end subroutine dense_of

  ! ----------------------------------------------------------- helpers

  ! Sort by distance to sigma; vectors as v at the nodes, largest entry = 1.
  subroutine store_result(pen, k, lam, eta, x, sigma, want_vectors, res)
    type(pencil_t), intent(in) :: pen
    integer, intent(in) :: k
    complex(dp), intent(in) :: lam(k), x(pen%n, k), sigma
    real(dp), intent(in) :: eta(k)
    logical, intent(in) :: want_vectors
    type(eigen_result_t), intent(inout) :: res
    integer :: order(k), i, j, g, imax
    complex(dp) :: vv(pen%nlin, pen%nnodes), flat(pen%nlin * pen%nnodes)
    call sort_desc(-abs(lam - sigma), order)
    res%nfound = k
    allocate (res%lambda(k), res%backward(k))
    res%lambda = lam(order)
    res%backward = eta(order)
    if (.not. want_vectors) return
    allocate (res%vec(pen%nlin, pen%nnodes, k))
    do j = 1, k
       i = order(j)
       do g = 1, pen%nnodes
          vv(:, g) = x((g - 1) * pen%nz + 1:(g - 1) * pen%nz + pen%nlin, i)
       end do
       flat = reshape(vv, [size(vv)])
       imax = maxloc(abs(flat), 1)
       res%vec(:, :, j) = vv / flat(imax)
    end do
  end subroutine store_result

  ! A fixed start vector of unit length (reproducible: no random-number state).
  pure subroutine start_vector(x)
    complex(dp), intent(out) :: x(:)
    integer :: i
    do i = 1, size(x)
       x(i) = cmplx(1.0_dp + 0.5_dp * sin(1.7_dp * i), 0.3_dp * cos(2.3_dp * i), dp)
    end do
    x = x / norm2c(x)
  end subroutine start_vector

  pure real(dp) function norm2c(x)
    complex(dp), intent(in) :: x(:)
    norm2c = sqrt(sum(real(x)**2 + aimag(x)**2))
  end function norm2c

  ! Indices ordering key descending (insertion sort; stable, n small or once).
  pure subroutine sort_desc(key, order)
    real(dp), intent(in) :: key(:)
    integer, intent(out) :: order(size(key))
    integer :: i, j, t
    order = [(i, i = 1, size(key))]
    do i = 2, size(key)
       t = order(i)
       j = i - 1
       do while (j >= 1)
          if (key(order(j)) >= key(t)) exit
          order(j + 1) = order(j)
          j = j - 1
       end do
       order(j + 1) = t
    end do
  end subroutine sort_desc

end module spectrum
