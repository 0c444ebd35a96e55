! The record of one run: every point's summary (the b-file row) and the
! labelled solutions (the s-file entries), grown as the run goes; the point
! type codes and the run's status codes that Python reads back.
module branch_record
  use coathanger_kinds, only: dp
  implicit none
  private

  ! AUTO-07p type codes for BVPs.
  integer, parameter, public :: ty_regular = 0, ty_labelled = 4, ty_lp = 5, ty_bp = 6, &
       ty_uz = -4, ty_ep = 9, ty_mx = -9, ty_hb = 3, ty_pd = 7, ty_tr = 8
  ! Equilibria (IPS=1) in AUTO's codes: BP 1, LP 2 (HB is 3 for both).
  integer, parameter, public :: ty_bp_ae = 1, ty_lp_ae = 2
  ! Hamiltonian-Hopf: AUTO has no code; coathanger's is 13, named 'HH' by
  ! results.ty_name (AUTO would read 13 as an HB on a branch with ITPST = 1).
  integer, parameter, public :: ty_hh = 13
  ! How a run ended (engine.py STATUS_*).
  integer, parameter, public :: status_ok = 0, status_mx = 1, status_nan = 2, &
       status_input = 3, status_singular = 4, status_cancelled = 5

  type, public :: branch_record_t
     integer :: npoints = 0
     integer, allocatable :: pt(:), ty(:), lab(:), nit(:)
     real(dp), allocatable :: par(:,:), l2norm(:), step(:)
     real(dp), allocatable :: umax(:,:), umin(:,:), ustart(:,:), uend(:,:)
     ! With NEIG > 0: each point's eigenvalues (neig, npoints; nfound of them,
     ! the rest 0) and its count of unstable ones (-1: no spectrum there).
     ! Real and imaginary parts apart: the record crosses to Python as it is
     ! (api.f90), and f90wrap hands a complex(dp) component back as complex64.
     integer :: neig = 0
     real(dp), allocatable :: eig_re(:,:), eig_im(:,:)
     integer, allocatable :: nfound(:), nunstable(:)
     integer :: nsol = 0
     integer, allocatable :: sol_lab(:), sol_ty(:), sol_pt(:)
     real(dp), allocatable :: sol_eig_re(:,:), sol_eig_im(:,:)
     integer, allocatable :: sol_nfound(:)
     real(dp), allocatable :: sol_t(:,:), sol_u(:,:,:), sol_par(:,:), sol_udot(:,:,:), sol_pardot(:,:)
     integer :: status = status_ok
     character(len=512) :: message = ''
     ! Events whose test changed sign but that could not be located: the
     ! run went on past them; the first one is described in warning.
     integer :: nunlocated = 0
     character(len=512) :: warning = ''
     integer :: nsteps = 0, nnewton = 0, nfactor = 0
     ! Points whose spectrum failed (stability unknown there), the first described.
     integer :: nspecfail = 0
     character(len=256) :: specwhy = ''
  end type branch_record_t

  public :: record_point, retype_last, record_fail, record_unlocated, l2norm

contains

  subroutine record_fail(rec, status, message)
    type(branch_record_t), intent(inout) :: rec
    integer, intent(in) :: status
    character(len=*), intent(in) :: message
    rec%status = status
    rec%message = message
  end subroutine record_fail

  ! An event seen between two points that could not be located.
  subroutine record_unlocated(rec, message)
    type(branch_record_t), intent(inout) :: rec
    character(len=*), intent(in) :: message
    rec%nunlocated = rec%nunlocated + 1
    if (rec%nunlocated == 1) rec%warning = message
  end subroutine record_unlocated

  ! One point of the branch (u: node values, t: the mesh, wnode: the node
  ! quadrature weights for the L2 norm); with keep_solution it gets the
  ! next label and its solution is stored.
  ! eig(1:nfound): the point's eigenvalues (nfound = -1: none computed),
  ! nunstable how many are unstable (-1 unknown).
  subroutine record_point(rec, u, par, udot, pdot, t, wnode, pt, ty, lab, nit, ds, keep_solution, &
       eig, nfound, nunstable)
    type(branch_record_t), intent(inout) :: rec
    real(dp), intent(in) :: u(:,:), par(:), udot(:,:), pdot(:), t(:), wnode(:)
    integer, intent(in) :: pt, ty, nit
    integer, intent(inout) :: lab
    real(dp), intent(in) :: ds
    logical, intent(in) :: keep_solution
    complex(dp), intent(in) :: eig(:)
    integer, intent(in) :: nfound, nunstable
    integer :: n, label
    rec%neig = size(eig)
    call grow_points(rec, size(u, 1), size(par))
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
    rec%par(:, n) = par
    rec%l2norm(n) = l2norm(u, wnode)
    rec%umax(:, n) = maxval(u, dim=2)
    rec%umin(:, n) = minval(u, dim=2)
    rec%ustart(:, n) = u(:, 1)
    rec%uend(:, n) = u(:, size(u, 2))
    rec%eig_re(:, n) = 0.0_dp
    rec%eig_im(:, n) = 0.0_dp
    if (nfound > 0) then
       rec%eig_re(1:nfound, n) = real(eig(1:nfound))
       rec%eig_im(1:nfound, n) = aimag(eig(1:nfound))
    end if
    rec%nfound(n) = nfound
    rec%nunstable(n) = nunstable
    rec%nsteps = pt
    if (keep_solution) call store_solution(rec, u, par, udot, pdot, t, pt, ty, label)
  end subroutine record_point

  ! The last recorded point becomes type ty (an end point at NMX), labelled
  ! and stored if it was not.
  subroutine retype_last(rec, u, par, udot, pdot, t, ty, lab)
    type(branch_record_t), intent(inout) :: rec
    real(dp), intent(in) :: u(:,:), par(:), udot(:,:), pdot(:), t(:)
    integer, intent(in) :: ty
    integer, intent(inout) :: lab
    integer :: n
    n = rec%npoints
    if (rec%ty(n) /= ty_regular .and. rec%ty(n) /= ty_labelled) return
    rec%ty(n) = ty
    if (rec%lab(n) == 0) then
       lab = lab + 1
       rec%lab(n) = lab
       call store_solution(rec, u, par, udot, pdot, t, abs(rec%pt(n)), ty, lab)
    else
       rec%sol_ty(rec%nsol) = ty
    end if
  end subroutine retype_last

  pure real(dp) function l2norm(u, wnode)
    real(dp), intent(in) :: u(:,:), wnode(:)
    integer :: i
    l2norm = 0.0_dp
    do i = 1, size(u, 2)
       l2norm = l2norm + wnode(i) * sum(u(:, i)**2)
    end do
    l2norm = sqrt(l2norm)
  end function l2norm

  subroutine store_solution(rec, u, par, udot, pdot, t, pt, ty, label)
    type(branch_record_t), intent(inout) :: rec
    real(dp), intent(in) :: u(:,:), par(:), udot(:,:), pdot(:), t(:)
    integer, intent(in) :: pt, ty, label
    integer :: n
    call grow_solutions(rec, size(u, 1), size(u, 2), size(par), size(pdot), size(t) - 1)
    rec%nsol = rec%nsol + 1
    n = rec%nsol
    rec%sol_lab(n) = label
    rec%sol_ty(n) = ty
    rec%sol_pt(n) = pt
    rec%sol_t(:, n) = t
    rec%sol_u(:, :, n) = u
    rec%sol_par(:, n) = par
    rec%sol_udot(:, :, n) = udot
    rec%sol_pardot(:, n) = pdot
    ! The eigenvalues of the point stored (always the last one recorded).
    rec%sol_eig_re(:, n) = rec%eig_re(:, rec%npoints)
    rec%sol_eig_im(:, n) = rec%eig_im(:, rec%npoints)
    rec%sol_nfound(n) = rec%nfound(rec%npoints)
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
    call grow_i(rec%nfound); call grow_i(rec%nunstable)
    call grow_r2(rec%eig_re, rec%neig); call grow_r2(rec%eig_im, rec%neig)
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
    allocate(bi(cap)); bi = 0; if (n > 0) bi(1:n) = rec%sol_nfound(1:n); call move_alloc(bi, rec%sol_nfound)
    allocate(b2(rec%neig, cap)); b2 = 0; if (n > 0) b2(:, 1:n) = rec%sol_eig_re(:, 1:n)
    call move_alloc(b2, rec%sol_eig_re)
    allocate(b2(rec%neig, cap)); b2 = 0; if (n > 0) b2(:, 1:n) = rec%sol_eig_im(:, 1:n)
    call move_alloc(b2, rec%sol_eig_im)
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

end module branch_record
