! Bordered almost-block-diagonal solver for the collocation system.
!
! Rows: ntst collocation blocks (ncol*ndim rows each, coupling the ncol+1
! nodes of one interval and the free parameters), nbc boundary rows (u at
! s=0 and s=1, parameters) and ndense dense rows (integral conditions and
! the continuation row, touching every node). Elimination order:
!  1. condensation of parameters: per interval, the interior nodes;
!  2. sequential elimination of the interior mesh nodes;
!  3. a dense final system in u(0), u(1) and the free parameters.
! Each step is an LU with partial pivoting of a tall panel (LAPACK), so the
! cost is linear in ntst. Factors are kept for repeated right-hand sides.
module abd_solver
  use coathanger_kinds, only: dp
  use, intrinsic :: ieee_arithmetic, only: ieee_is_nan
  implicit none
  private

  type, public :: abd_system
     integer :: ndim = 0, ntst = 0, ncol = 0, nfpar = 0, nbc = 0, ndense = 0
     integer :: nint_cols = 0, ncoll = 0, ny = 0, nfinal = 0
     ! Collocation blocks, columns [interior | left | right | parameters].
     real(dp), allocatable :: coll(:,:,:)
     ! Boundary rows, columns [u(0) | u(1) | parameters].
     real(dp), allocatable :: bc(:,:)
     ! Dense rows: interior nodes per interval, mesh nodes, parameters.
     real(dp), allocatable :: dense_int(:,:,:), dense_mesh(:,:,:), dense_p(:,:)
     ! Factors.
     integer, allocatable :: piv_c(:,:), piv_m(:,:), piv_f(:)
     real(dp), allocatable :: stack(:,:,:), w_m(:,:,:), final(:,:)
     ! What abd_reborder needs: the dense rows as assembled (the caller
     ! writes new ones here), the final system's first ndim+nbc rows before
     ! its LU, and the panels' share of the determinant.
     real(dp), allocatable :: dense_int0(:,:,:), dense_mesh0(:,:,:), dense_p0(:,:), final0(:,:)
     real(dp) :: log_det_panels = 0.0_dp
     integer :: det_sign_panels = 1
     logical :: factored = .false.
     ! With want_det the determinant is accumulated (BP test); without, only
     ! a NaN among the pivots is recorded, as log_det = NaN.
     logical :: want_det = .true.
     real(dp) :: log_det = 0.0_dp
     integer :: det_sign = 1
     ! First exactly zero pivot of the final LU (0: none). A branch point hit
     ! exactly has one: solves then take the solution with that free
     ! unknown 0 and abd_null_vector gives the null vector.
     integer :: null_pivot = 0
  end type abd_system

  public :: abd_allocate, abd_factor, abd_solve, abd_reborder, abd_null_vector

  ! Columns per block of the panel LU (eliminate_panel); measured best at
  ! 8-16 for NDIM = 18..42, NCOL = 6 (benchmarks/condensation_panel.f90).
  integer, parameter :: panel_block = 12

contains

  subroutine abd_allocate(sys, ndim, ntst, ncol, nfpar, nbc, ndense)
    type(abd_system), intent(inout) :: sys
    integer, intent(in) :: ndim, ntst, ncol, nfpar, nbc, ndense
    if (allocated(sys%coll)) then
       if (sys%ndim == ndim .and. sys%ntst == ntst .and. sys%ncol == ncol .and. &
           sys%nfpar == nfpar .and. sys%nbc == nbc .and. sys%ndense == ndense) return
       deallocate(sys%coll, sys%bc, sys%dense_int, sys%dense_mesh, sys%dense_p, &
            sys%piv_c, sys%piv_m, sys%piv_f, sys%stack, sys%w_m, sys%final, &
            sys%dense_int0, sys%dense_mesh0, sys%dense_p0, sys%final0)
    end if
    sys%ndim = ndim; sys%ntst = ntst; sys%ncol = ncol
    sys%nfpar = nfpar; sys%nbc = nbc; sys%ndense = ndense
    sys%nint_cols = (ncol - 1) * ndim
    sys%ncoll = ncol * ndim
    sys%ny = 2 * ndim + nfpar
    sys%nfinal = 2 * ndim + nfpar
    allocate(sys%coll(sys%ncoll, sys%nint_cols + sys%ny, ntst))
    allocate(sys%bc(nbc, sys%ny))
    allocate(sys%dense_int(ndense, sys%nint_cols, ntst), sys%dense_mesh(ndense, ndim, 0:ntst))
    allocate(sys%dense_p(ndense, nfpar))
    allocate(sys%piv_c(sys%nint_cols, ntst), sys%piv_m(ndim, 2:max(2, ntst)), sys%piv_f(sys%nfinal))
    allocate(sys%stack(2 * ndim, ndim + sys%ny, 2:max(2, ntst)), sys%w_m(ndense, ndim, 2:max(2, ntst)))
    allocate(sys%final(sys%nfinal, sys%nfinal))
    allocate(sys%dense_int0(ndense, sys%nint_cols, ntst), sys%dense_mesh0(ndense, ndim, 0:ntst))
    allocate(sys%dense_p0(ndense, nfpar), sys%final0(ndim + nbc, sys%nfinal))
    sys%factored = .false.
  end subroutine abd_allocate

  ! LU of a tall panel w(:, 1:n) with partial pivoting; the rest columns
  ! w(:, n+1:n+nrest) and the dense rows are reduced by it. On return
  ! w(1:n, n+1:) holds L11^-1 P rest (the back-substitution rows) and
  ! w(n+1:m, n+1:) the reduced equations; dpanel holds the dense multipliers
  ! W = D U11^-1. The LU is blocked by panel_block columns, each block's
  ! update applied to the rest columns too, as dgetrf does to its own
  ! trailing columns: the rest's reduction is then mostly dgemm, instead of
  ! one n x nrest dtrsm (docs/performance.md: 1.4-1.5x on the panels at
  ! NDIM = 18..42 with the machine's OpenBLAS). The factors are dgetrf's.
  subroutine eliminate_panel(m, n, nrest, w, nd, dpanel, drest, ipiv, want_det, &
       log_det, det_sign, info)
    integer, intent(in) :: m, n, nrest, nd
    real(dp), intent(inout) :: w(m, n + nrest), dpanel(nd, n), drest(nd, nrest)
    integer, intent(out) :: ipiv(n), info
    logical, intent(in) :: want_det
    real(dp), intent(inout) :: log_det
    integer, intent(inout) :: det_sign
    integer :: jb, b, nc
    nc = n + nrest
    do jb = 1, n, panel_block
       b = min(panel_block, n - jb + 1)
       call dgetrf(m - jb + 1, b, w(jb, jb), m, ipiv(jb), info)
       if (info /= 0) then
          info = info + jb - 1
          return
       end if
       ipiv(jb:jb + b - 1) = ipiv(jb:jb + b - 1) + jb - 1
       if (jb > 1) call dlaswp(jb - 1, w, m, jb, jb + b - 1, ipiv, 1)
       call dlaswp(nc - jb - b + 1, w(1, jb + b), m, jb, jb + b - 1, ipiv, 1)
       call dtrsm('L', 'L', 'N', 'U', b, nc - jb - b + 1, 1.0_dp, w(jb, jb), m, w(jb, jb + b), m)
       if (m > jb + b - 1) call dgemm('N', 'N', m - jb - b + 1, nc - jb - b + 1, b, -1.0_dp, &
            w(jb + b, jb), m, w(jb, jb + b), m, 1.0_dp, w(jb + b, jb + b), m)
    end do
    call add_pivots(n, w, m, ipiv, want_det, log_det, det_sign)
    call reduce_dense(m, n, w, nrest, w(1, n + 1), nd, dpanel, drest)
  end subroutine eliminate_panel

  ! The dense rows' part of a panel elimination: W = D U11^-1, drest -= W rest(1:n,:).
  subroutine reduce_dense(m, n, panel, nrest, rest, nd, dpanel, drest)
    integer, intent(in) :: m, n, nrest, nd
    real(dp), intent(in) :: panel(m, n), rest(m, nrest)
    real(dp), intent(inout) :: dpanel(nd, n), drest(nd, nrest)
    if (nd == 0) return
    call dtrsm('R', 'U', 'N', 'N', nd, n, 1.0_dp, panel, m, dpanel, nd)
    call dgemm('N', 'N', nd, nrest, n, -1.0_dp, dpanel, nd, rest, m, 1.0_dp, drest, nd)
  end subroutine reduce_dense

  ! The pivots' share of the determinant (sign, log magnitude); without
  ! want_det only a NaN pivot is recorded (log_det becomes NaN).
  subroutine add_pivots(n, a, lda, ipiv, want_det, log_det, det_sign)
    integer, intent(in) :: n, lda, ipiv(n)
    real(dp), intent(in) :: a(lda, n)
    logical, intent(in) :: want_det
    real(dp), intent(inout) :: log_det
    integer, intent(inout) :: det_sign
    integer :: i
    real(dp) :: s
    if (want_det) then
       do i = 1, n
          if (ipiv(i) /= i) det_sign = -det_sign
          if (a(i, i) < 0.0_dp) det_sign = -det_sign
          log_det = log_det + log(abs(a(i, i)))
       end do
    else
       s = 0.0_dp
       do i = 1, n
          s = s + a(i, i)
       end do
       if (ieee_is_nan(s)) log_det = s
    end if
  end subroutine add_pivots

  ! Apply a panel's elimination to a right-hand side.
  subroutine forward_panel(m, n, panel, ipiv, nd, w, r, rd)
    integer, intent(in) :: m, n, nd
    real(dp), intent(in) :: panel(m, n), w(nd, n)
    integer, intent(in) :: ipiv(n)
    real(dp), intent(inout) :: r(m), rd(nd)
    call dlaswp(1, r, m, 1, n, ipiv, 1)
    call dtrsv('L', 'N', 'U', n, panel, m, r, 1)
    if (m > n) call dgemv('N', m - n, n, -1.0_dp, panel(n + 1, 1), m, r, 1, 1.0_dp, r(n + 1), 1)
    if (nd > 0) call dgemv('N', nd, n, -1.0_dp, w, nd, r, 1, 1.0_dp, rd, 1)
  end subroutine forward_panel

  ! x = U11^-1 (rtilde - Rtilde y)
  subroutine back_panel(m, n, panel, rest, ny, y, rtilde, x)
    integer, intent(in) :: m, n, ny
    real(dp), intent(in) :: panel(m, n), rest(m, ny), y(ny), rtilde(n)
    real(dp), intent(out) :: x(n)
    x = rtilde
    call dgemv('N', n, ny, -1.0_dp, rest, m, y, 1, 1.0_dp, x, 1)
    call dtrsv('U', 'N', 'N', n, panel, m, x, 1)
  end subroutine back_panel

  subroutine abd_factor(sys, info)
    type(abd_system), intent(inout) :: sys
    integer, intent(out) :: info
    integer :: j, n, nd, ndim, ny
    real(dp), allocatable :: drest(:,:)
    n = sys%nint_cols; nd = sys%ndense; ndim = sys%ndim; ny = sys%ny
    sys%factored = .false.
    sys%log_det = 0.0_dp
    sys%det_sign = 1
    sys%dense_int0 = sys%dense_int
    sys%dense_mesh0 = sys%dense_mesh
    sys%dense_p0 = sys%dense_p
    allocate(drest(nd, ny))
    ! 1. Condensation of the interior nodes of each interval.
    do j = 1, sys%ntst
       call pack_dense(sys, j - 1, j, drest)
       call eliminate_panel(sys%ncoll, n, ny, sys%coll(:, :, j), &
            nd, sys%dense_int(:, :, j), drest, sys%piv_c(:, j), sys%want_det, sys%log_det, &
            sys%det_sign, info)
       if (info /= 0) then
          info = j
          return
       end if
       call unpack_dense(sys, j - 1, j, drest)
    end do
    ! 2. Sequential elimination of mesh nodes 1..ntst-1. The accumulated
    ! block (ndim rows in [u(0) | node j-1 | p]) starts as interval 1's.
    do j = 2, sys%ntst
       associate (st => sys%stack(:, :, j))
         st = 0.0_dp
         if (j == 2) then
            st(1:ndim, 1:ndim) = sys%coll(n + 1:, n + ndim + 1:n + 2 * ndim, 1)
            st(1:ndim, ndim + 1:2 * ndim) = sys%coll(n + 1:, n + 1:n + ndim, 1)
            st(1:ndim, 3 * ndim + 1:) = sys%coll(n + 1:, n + 2 * ndim + 1:n + ny, 1)
         else
            st(1:ndim, 1:ndim) = sys%stack(ndim + 1:, 2 * ndim + 1:3 * ndim, j - 1)
            st(1:ndim, ndim + 1:2 * ndim) = sys%stack(ndim + 1:, ndim + 1:2 * ndim, j - 1)
            st(1:ndim, 3 * ndim + 1:) = sys%stack(ndim + 1:, 3 * ndim + 1:, j - 1)
         end if
         st(ndim + 1:, 1:ndim) = sys%coll(n + 1:, n + 1:n + ndim, j)
         st(ndim + 1:, 2 * ndim + 1:3 * ndim) = sys%coll(n + 1:, n + ndim + 1:n + 2 * ndim, j)
         st(ndim + 1:, 3 * ndim + 1:) = sys%coll(n + 1:, n + 2 * ndim + 1:n + ny, j)
         sys%w_m(:, :, j) = sys%dense_mesh(:, :, j - 1)
         call pack_dense(sys, 0, j, drest)
         call eliminate_panel(2 * ndim, ndim, ny, st, nd, &
              sys%w_m(:, :, j), drest, sys%piv_m(:, j), sys%want_det, sys%log_det, &
              sys%det_sign, info)
         if (info /= 0) then
            info = sys%ntst + j
            return
         end if
         call unpack_dense(sys, 0, j, drest)
       end associate
    end do
    ! 3. The final dense system in [u(0) | u(1) | p].
    if (sys%ntst == 1) then
       sys%final0(1:ndim, :) = sys%coll(n + 1:, n + 1:n + ny, 1)
    else
       sys%final0(1:ndim, :) = sys%stack(ndim + 1:, ndim + 1:, sys%ntst)
    end if
    sys%final0(ndim + 1:, :) = sys%bc
    sys%log_det_panels = sys%log_det
    sys%det_sign_panels = sys%det_sign
    sys%factored = .true.
    call factor_final(sys, drest, info)
  end subroutine abd_factor

  ! New dense rows (written by the caller into dense_int0, dense_mesh0,
  ! dense_p0) with the collocation blocks of the last abd_factor: only the
  ! dense rows are reduced again with the stored panel factors, and the
  ! final system refactored; a few per cent of abd_factor. info as abd_factor's.
  subroutine abd_reborder(sys, info)
    type(abd_system), intent(inout) :: sys
    integer, intent(out) :: info
    integer :: j, n, nd, ndim, ny
    real(dp), allocatable :: drest(:,:)
    n = sys%nint_cols; nd = sys%ndense; ndim = sys%ndim; ny = sys%ny
    if (.not. sys%factored) then
       info = 1
       return
    end if
    allocate(drest(nd, ny))
    sys%dense_int = sys%dense_int0
    sys%dense_mesh = sys%dense_mesh0
    sys%dense_p = sys%dense_p0
    do j = 1, sys%ntst
       call pack_dense(sys, j - 1, j, drest)
       call reduce_dense(sys%ncoll, n, sys%coll(:, 1:n, j), ny, sys%coll(:, n + 1:n + ny, j), nd, &
            sys%dense_int(:, :, j), drest)
       call unpack_dense(sys, j - 1, j, drest)
    end do
    do j = 2, sys%ntst
       sys%w_m(:, :, j) = sys%dense_mesh(:, :, j - 1)
       call pack_dense(sys, 0, j, drest)
       call reduce_dense(2 * ndim, ndim, sys%stack(:, 1:ndim, j), ny, sys%stack(:, ndim + 1:, j), nd, &
            sys%w_m(:, :, j), drest)
       call unpack_dense(sys, 0, j, drest)
    end do
    sys%log_det = sys%log_det_panels
    sys%det_sign = sys%det_sign_panels
    call factor_final(sys, drest, info)
  end subroutine abd_reborder

  ! LU of the final system: the reduced equations and boundary rows
  ! (final0) and the reduced dense rows (drest, packed here).
  subroutine factor_final(sys, drest, info)
    type(abd_system), intent(inout) :: sys
    real(dp), intent(inout) :: drest(:,:)
    integer, intent(out) :: info
    integer :: ndim, nf
    ndim = sys%ndim; nf = sys%nfinal
    associate (f => sys%final)
      f(1:ndim + sys%nbc, :) = sys%final0
      call pack_dense(sys, 0, sys%ntst, drest)
      f(ndim + sys%nbc + 1:, :) = drest
      call dgetrf(nf, nf, f, nf, sys%piv_f, info)
      sys%null_pivot = max(info, 0)
      if (info /= 0) then
         ! Exactly singular (dgetrf completes the factors): the determinant
         ! is zero; report it as tiny.
         sys%log_det = -huge(1.0_dp)
         info = -1
         return
      end if
      call add_pivots(nf, f, nf, sys%piv_f, sys%want_det, sys%log_det, sys%det_sign)
    end associate
    info = 0
  end subroutine factor_final

  ! Dense-row columns [node a | node b | p] gathered into one block.
  subroutine pack_dense(sys, a, b, drest)
    type(abd_system), intent(in) :: sys
    integer, intent(in) :: a, b
    real(dp), intent(out) :: drest(:,:)
    integer :: ndim
    ndim = sys%ndim
    drest(:, 1:ndim) = sys%dense_mesh(:, :, a)
    drest(:, ndim + 1:2 * ndim) = sys%dense_mesh(:, :, b)
    drest(:, 2 * ndim + 1:) = sys%dense_p
  end subroutine pack_dense

  subroutine unpack_dense(sys, a, b, drest)
    type(abd_system), intent(inout) :: sys
    integer, intent(in) :: a, b
    real(dp), intent(in) :: drest(:,:)
    integer :: ndim
    ndim = sys%ndim
    sys%dense_mesh(:, :, a) = drest(:, 1:ndim)
    sys%dense_mesh(:, :, b) = drest(:, ndim + 1:2 * ndim)
    sys%dense_p = drest(:, 2 * ndim + 1:)
  end subroutine unpack_dense

  ! Solve with the stored factors. r_coll(ncoll, ntst), r_bc(nbc), r_dense(ndense)
  ! are destroyed. Solution on the nodes x(ndim, ntst*ncol+1) and parameters xp.
  ! With an exactly singular final system: the solution whose free unknowns
  ! (zero pivots) are 0, of the consistent part of the right-hand side.
  subroutine abd_solve(sys, r_coll, r_bc, r_dense, x, xp)
    type(abd_system), intent(in) :: sys
    real(dp), intent(inout) :: r_coll(:,:), r_bc(:), r_dense(:)
    real(dp), intent(out) :: x(:,:), xp(:)
    call substitute(sys, r_coll, r_bc, r_dense, x, xp, 0)
  end subroutine abd_solve

  ! Null vector of an exactly singular system (sys%null_pivot > 0): the
  ! final unknown at the zero pivot set to 1, the others from U, then the
  ! nodes by back substitution with zero right-hand sides. Unnormalised.
  subroutine abd_null_vector(sys, x, xp)
    type(abd_system), intent(in) :: sys
    real(dp), intent(out) :: x(:,:), xp(:)
    real(dp) :: r_coll(sys%ncoll, sys%ntst), r_bc(sys%nbc), r_dense(sys%ndense)
    r_coll = 0.0_dp
    r_bc = 0.0_dp
    r_dense = 0.0_dp
    call substitute(sys, r_coll, r_bc, r_dense, x, xp, sys%null_pivot)
  end subroutine abd_null_vector

  ! Forward elimination, final solve, back substitution; unit_at > 0 sets
  ! that free unknown of the final system to 1 instead of 0.
  subroutine substitute(sys, r_coll, r_bc, r_dense, x, xp, unit_at)
    type(abd_system), intent(in) :: sys
    real(dp), intent(inout) :: r_coll(:,:), r_bc(:), r_dense(:)
    real(dp), intent(out) :: x(:,:), xp(:)
    integer, intent(in) :: unit_at
    integer :: j, n, nd, ndim, ny, ncol, nf
    real(dp), allocatable :: rs(:,:), acc(:), y(:), rhs_f(:,:)
    n = sys%nint_cols; nd = sys%ndense; ndim = sys%ndim; ny = sys%ny
    ncol = sys%ncol; nf = sys%nfinal
    allocate(rs(2 * ndim, 2:max(2, sys%ntst)), acc(ndim), y(ny), rhs_f(nf, 1))
    do j = 1, sys%ntst
       call forward_panel(sys%ncoll, n, sys%coll(:, 1:n, j), sys%piv_c(:, j), nd, &
            sys%dense_int(:, :, j), r_coll(:, j), r_dense)
    end do
    acc = r_coll(n + 1:, 1)
    do j = 2, sys%ntst
       rs(1:ndim, j) = acc
       rs(ndim + 1:, j) = r_coll(n + 1:, j)
       call forward_panel(2 * ndim, ndim, sys%stack(:, 1:ndim, j), sys%piv_m(:, j), nd, &
            sys%w_m(:, :, j), rs(:, j), r_dense)
       acc = rs(ndim + 1:, j)
    end do
    rhs_f(1:ndim, 1) = acc
    rhs_f(ndim + 1:ndim + sys%nbc, 1) = r_bc
    rhs_f(ndim + sys%nbc + 1:, 1) = r_dense
    call final_solve(sys, rhs_f(:, 1), unit_at)
    x(:, 1) = rhs_f(1:ndim, 1)
    x(:, sys%ntst * ncol + 1) = rhs_f(ndim + 1:2 * ndim, 1)
    xp = rhs_f(2 * ndim + 1:, 1)
    ! Mesh nodes, last to first: node j-1 from [u(0) | node j | p].
    do j = sys%ntst, 2, -1
       y(1:ndim) = x(:, 1)
       y(ndim + 1:2 * ndim) = x(:, j * ncol + 1)
       y(2 * ndim + 1:) = xp
       call back_panel(2 * ndim, ndim, sys%stack(:, 1:ndim, j), sys%stack(:, ndim + 1:, j), ny, y, &
            rs(1:ndim, j), x(:, (j - 1) * ncol + 1))
    end do
    ! Interior nodes of each interval from [left | right | p].
    do j = 1, sys%ntst
       y(1:ndim) = x(:, (j - 1) * ncol + 1)
       y(ndim + 1:2 * ndim) = x(:, j * ncol + 1)
       y(2 * ndim + 1:) = xp
       call back_interior(j)
    end do
  contains
    subroutine back_interior(jj)
      integer, intent(in) :: jj
      real(dp) :: xi(n)
      call back_panel(sys%ncoll, n, sys%coll(:, 1:n, jj), sys%coll(:, n + 1:n + ny, jj), ny, y, &
           r_coll(1:n, jj), xi)
      x(:, (jj - 1) * ncol + 2:jj * ncol) = reshape(xi, [ndim, ncol - 1])
    end subroutine back_interior
  end subroutine substitute

  ! b = F^-1 b with F's LU; at zero pivots the equation is dropped and its
  ! unknown set to 0 (1 at unit_at).
  subroutine final_solve(sys, b, unit_at)
    type(abd_system), intent(in) :: sys
    real(dp), intent(inout) :: b(:)
    integer, intent(in) :: unit_at
    integer :: i, nf, info
    nf = sys%nfinal
    if (sys%null_pivot == 0) then
       call dgetrs('N', nf, 1, sys%final, nf, sys%piv_f, b, nf, info)
       return
    end if
    call dlaswp(1, b, nf, 1, nf, sys%piv_f, 1)
    call dtrsv('L', 'N', 'U', nf, sys%final, nf, b, 1)
    do i = nf, 1, -1
       if (sys%final(i, i) == 0.0_dp) then
          b(i) = merge(1.0_dp, 0.0_dp, i == unit_at)
       else
          b(i) = (b(i) - dot_product(sys%final(i, i + 1:nf), b(i + 1:nf))) / sys%final(i, i)
       end if
    end do
  end subroutine final_solve

end module abd_solver
