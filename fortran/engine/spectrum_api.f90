! The spectrum's face to Python (wrapped by f90wrap beside api.f90).
! Inputs arrive by argument; every output lands in a spectrum_run value.
module spectrum_api
  use coathanger_kinds, only: dp
  use iso_c_binding, only: c_intptr_t
  use spectrum, only: linear_problem_t, pencil_t, eigen_result_t, linear_problem_from_addresses, &
       assemble_pencil, eigs_shift_invert, eigs_dense, spec_ok, spec_input, stability_check_t, &
       check_rightmost, backward_bound
  use mesh, only: interpolate_solution
  use, intrinsic :: ieee_arithmetic, only: ieee_is_finite
  implicit none
  private

  integer, parameter, public :: method_arnoldi = 0, method_dense = 1

  type, public :: spectrum_run
     integer :: status = 0
     character(len=512) :: message = ''
     integer :: nfound = 0, nlin = 0, nnodes = 0, order = 0, degree = 0
     integer :: nfactor = 0, nop = 0, nrestart = 0
     real(dp), allocatable :: lambda_re(:), lambda_im(:), backward(:), estimate(:)
     real(dp), allocatable :: vec_re(:,:,:), vec_im(:,:,:)
     integer :: nrejected = 0                       ! spurious Ritz values left out
     real(dp) :: backward_bound = 0.0_dp            ! the rounding bound they exceed
     real(dp), allocatable :: rejected_re(:), rejected_im(:)
     ! The rightmost check (spectrum.f90 check_rightmost), with rightmost = 1:
     ! verdict 0 undecided (message says why), 1 stable, 2 unstable; the known
     ! eigenvalue of largest real part; the discs searched; its cost.
     integer :: verdict = 0, nright = 0, npoles = 0, check_nfactor = 0, check_nop = 0, check_nrejected = 0
     real(dp) :: rightmost_re = 0.0_dp, rightmost_im = 0.0_dp, radius = 0.0_dp
     real(dp), allocatable :: pole(:), reach(:)   ! (npoles)
  end type spectrum_run

  public :: compute_spectrum

contains

  ! Eigenvalues of the collocated linearisation nearest shift, sorted by
  ! distance. method: method_arnoldi or method_dense; want_vectors and
  ! estimate are 0/1. With estimate, the same spectrum on the mesh with
  ! every interval halved (the solution interpolated) gives
  ! estimate(i) = distance of lambda(i) to the nearest refined eigenvalue.
  ! refine (0/1): Newton on the Arnoldi eigenpairs to rounding level.
  ! rightmost (0/1, Arnoldi only): whether any eigenvalue lies right of the
  ! imaginary axis (Re lam > axis_tol max(1, |lam|)), beyond the reported ones.
  subroutine compute_spectrum(run, ode_addr, bc_addr, ic_addr, ndim, npar, nlin, nbc, nq, &
       ntst, ncol, nnodes, t, u, par, count, shift_re, shift_im, method, want_vectors, estimate, &
       tol, refine, rightmost, axis_tol)
    type(spectrum_run), intent(inout) :: run
    integer(kind=8), intent(in) :: ode_addr, bc_addr, ic_addr
    integer, intent(in) :: ndim, npar, nlin, nbc, nq, ntst, ncol, nnodes
    real(dp), intent(in) :: t(ntst + 1), u(ndim, nnodes), par(npar)
    integer, intent(in) :: count, method, want_vectors, estimate, refine, rightmost
    real(dp), intent(in) :: shift_re, shift_im, tol, axis_tol
    type(linear_problem_t) :: lp
    type(pencil_t) :: pen
    type(eigen_result_t) :: res, fine
    type(stability_check_t) :: chk
    real(dp), allocatable :: t2(:), u2(:,:)
    complex(dp) :: sigma
    integer :: j, k, count2

    run%status = spec_ok
    run%message = ''
    run%nfound = 0
    if (ode_addr == 0 .or. bc_addr == 0 .or. ic_addr == 0) then
       call fail('a linearisation routine address is null')
       return
    end if
    if (ntst < 1 .or. ncol < 1) then
       call fail('NTST and NCOL must be at least 1')
       return
    end if
    if (nnodes /= ntst * ncol + 1) then
       call fail('the solution has the wrong number of nodes for its NTST and NCOL')
       return
    end if
    if (nlin < 1 .or. nbc < 0 .or. nq < 0 .or. nbc + nq /= nlin) then
       call fail('the linearisation needs NBC + NQ = NLIN >= 1 conditions')
       return
    end if
    if (count < 1) then
       call fail('count must be at least 1')
       return
    end if
    if (method /= method_arnoldi .and. method /= method_dense) then
       call fail('unknown method (0 = shift-invert Arnoldi, 1 = dense QZ)')
       return
    end if
    if (any(t(2:) <= t(1:ntst))) then
       call fail('the mesh is not strictly increasing')
       return
    end if
    if (.not. (all(ieee_is_finite(u)) .and. all(ieee_is_finite(par)) .and. ieee_is_finite(shift_re) &
         .and. ieee_is_finite(shift_im) .and. ieee_is_finite(tol))) then
       call fail('the solution, parameters, shift or tolerance are not finite')
       return
    end if
    if (.not. (tol > 0.0_dp .and. tol < 1.0_dp)) then
       call fail('tol must lie in (0, 1)')
       return
    end if
    if (rightmost /= 0 .and. (method /= method_arnoldi .or. .not. (axis_tol >= 0.0_dp))) then
       call fail('the rightmost check needs method = Arnoldi and axis_tol >= 0')
       return
    end if
    call linear_problem_from_addresses(lp, int(ode_addr, c_intptr_t), int(bc_addr, c_intptr_t), &
         int(ic_addr, c_intptr_t), ndim, npar, nlin, nbc, nq)
    sigma = cmplx(shift_re, shift_im, dp)

    call solve(ntst, t, u, count, .false., res)
    if (res%status /= spec_ok) then
       run%status = res%status
       run%message = res%message
       return
    end if
    run%nlin = nlin; run%nnodes = nnodes; run%order = pen%n * pen%degree; run%degree = pen%degree
    run%nfactor = res%nfactor; run%nop = res%nop; run%nrestart = res%nrestart
    run%nfound = res%nfound
    run%lambda_re = real(res%lambda); run%lambda_im = aimag(res%lambda)
    run%backward = res%backward
    if (want_vectors /= 0) then
       run%vec_re = real(res%vec); run%vec_im = aimag(res%vec)
    end if
    run%nrejected = res%nrejected
    run%backward_bound = backward_bound(pen)
    if (res%nrejected > 0) then
       run%rejected_re = real(res%rejected); run%rejected_im = aimag(res%rejected)
    end if
    if (rightmost /= 0) then
       call check_rightmost(pen, sigma, res, axis_tol, chk)
       run%verdict = chk%verdict; run%message = chk%why; run%nright = chk%nright
       run%rightmost_re = real(chk%rightmost); run%rightmost_im = aimag(chk%rightmost)
       run%radius = chk%radius; run%npoles = chk%npoles
       run%pole = chk%pole(1:chk%npoles); run%reach = chk%reach(1:chk%npoles)
       run%check_nfactor = chk%nfactor; run%check_nop = chk%nop; run%check_nrejected = chk%nrejected
    end if
    if (estimate == 0) return

    allocate (t2(2 * ntst + 1), u2(ndim, 2 * ntst * ncol + 1))
    do j = 1, ntst
       t2(2 * j - 1) = t(j)
       t2(2 * j) = 0.5_dp * (t(j) + t(j + 1))
    end do
    t2(2 * ntst + 1) = t(ntst + 1)
    call interpolate_solution(ndim, ntst, ncol, t, u, 2 * ntst, ncol, t2, u2)
    count2 = count + 2   ! a margin for eigenvalues that trade places under refinement
    call solve(2 * ntst, t2, u2, count2, .true., fine)
    if (fine%status /= spec_ok) then
       run%status = fine%status
       run%message = 'on the refined mesh (convergence estimate): '//trim(fine%message)
       return
    end if
    allocate (run%estimate(res%nfound))
    do k = 1, res%nfound
       run%estimate(k) = minval(abs(fine%lambda - res%lambda(k)))
    end do

  contains

    ! clip: at most the order of the pencil (the refined spectrum only).
    subroutine solve(nt, tm, um, cnt, clip, out)
      integer, intent(in) :: nt, cnt
      logical, intent(in) :: clip
      real(dp), intent(in) :: tm(nt + 1), um(ndim, nt * ncol + 1)
      type(eigen_result_t), intent(inout) :: out
      integer :: st, nw
      call assemble_pencil(lp, nt, ncol, tm, um, par, pen, st, out%message)
      if (st /= spec_ok) then
         out%status = st
         return
      end if
      nw = cnt
      if (clip) nw = min(cnt, pen%n * pen%degree)
      if (method == method_dense) then
         call eigs_dense(pen, nw, sigma, want_vectors /= 0, out)
      else
         call eigs_shift_invert(pen, nw, sigma, want_vectors /= 0, tol, refine /= 0, out)
      end if
    end subroutine solve

    subroutine fail(text)
      character(len=*), intent(in) :: text
      run%status = spec_input
      run%message = text
    end subroutine fail

  end subroutine compute_spectrum

end module spectrum_api
