! The engine's face to Python (the only module wrapped by f90wrap).
! Inputs arrive by argument; every output lands in a continuation_run value.
module coathanger_api
  use coathanger_kinds, only: dp
  use iso_c_binding, only: c_intptr_t
  use problem_interface, only: problem_t, problem_from_addresses
  use continuation, only: settings_t, branch_record_t, run_branch, status_input
  implicit none
  private

  ! Order of the integer and real constants (mirrors engine.py INT_KEYS/REAL_KEYS).
  integer, parameter, public :: n_int_consts = 16, n_real_consts = 10

  type, public :: continuation_run
     integer :: status = 0
     character(len=512) :: message = ''
     integer :: ndim = 0, npar = 0, nfpar = 0
     integer :: npoints = 0
     integer, allocatable :: pt(:), ty(:), lab(:), nit(:)
     real(dp), allocatable :: par(:,:)
     real(dp), allocatable :: l2norm(:), step(:)
     real(dp), allocatable :: umax(:,:), umin(:,:), ustart(:,:), uend(:,:)
     integer :: nsol = 0, nnodes = 0, ntst = 0, ncol = 0
     integer, allocatable :: sol_lab(:), sol_ty(:), sol_pt(:)
     real(dp), allocatable :: sol_t(:,:)
     real(dp), allocatable :: sol_u(:,:,:)
     real(dp), allocatable :: sol_par(:,:)
     real(dp), allocatable :: sol_udot(:,:,:)
     real(dp), allocatable :: sol_pardot(:,:)
     integer :: nsteps = 0, nnewton = 0, nfactor = 0
  end type continuation_run

  public :: run_continuation

contains

  ! iconst: NTST NCOL IAD ISP ISW ILP NMX NPR ITNW NWTN IADS ITMX STOP_BP STOP_LP (2 spare)
  ! rconst: DS DSMIN DSMAX EPSL EPSU EPSS RL0 RL1 A0 A1
  subroutine run_continuation(run, func_addr, bcnd_addr, icnd_addr, ndim, nbc, nint, npar, &
       nfpar, icp, iconst, rconst, thl, thu, nuzr, uzr_index, uzr_value, uzr_stop, &
       start_mode, ntst0, ncol0, nnodes0, t0, u0, par0, udot0, pardot0, label0)
    type(continuation_run), intent(inout) :: run
    integer(kind=8), intent(in) :: func_addr, bcnd_addr, icnd_addr
    integer, intent(in) :: ndim, nbc, nint, npar, nfpar
    integer, intent(in) :: icp(nfpar)
    integer, intent(in) :: iconst(n_int_consts)
    real(dp), intent(in) :: rconst(n_real_consts)
    real(dp), intent(in) :: thl(npar), thu(ndim)
    integer, intent(in) :: nuzr
    integer, intent(in) :: uzr_index(nuzr), uzr_stop(nuzr)
    real(dp), intent(in) :: uzr_value(nuzr)
    integer, intent(in) :: start_mode, ntst0, ncol0, nnodes0
    real(dp), intent(in) :: t0(ntst0 + 1), u0(ndim, nnodes0), par0(npar)
    real(dp), intent(in) :: udot0(ndim, nnodes0), pardot0(nfpar)
    integer, intent(in) :: label0
    type(problem_t) :: prob
    type(settings_t) :: st
    type(branch_record_t) :: rec

    if (nnodes0 /= ntst0 * ncol0 + 1) then
       run%status = status_input
       run%message = 'the starting solution has the wrong number of nodes for its NTST and NCOL'
       return
    end if
    if (func_addr == 0 .or. bcnd_addr == 0 .or. icnd_addr == 0) then
       run%status = status_input
       run%message = 'a problem routine address is null'
       return
    end if
    call problem_from_addresses(prob, int(func_addr, c_intptr_t), int(bcnd_addr, c_intptr_t), &
         int(icnd_addr, c_intptr_t), ndim, nbc, nint, npar)
    st%ntst = iconst(1); st%ncol = iconst(2); st%iad = iconst(3); st%isp = iconst(4)
    st%ilp = iconst(6); st%nmx = iconst(7); st%npr = iconst(8)
    st%itnw = iconst(9); st%nwtn = iconst(10); st%iads = iconst(11); st%itmx = iconst(12)
    st%stop_bp = iconst(13); st%stop_lp = iconst(14)
    st%ds = rconst(1); st%dsmin = rconst(2); st%dsmax = rconst(3)
    st%epsl = rconst(4); st%epsu = rconst(5); st%epss = rconst(6)
    st%rl0 = rconst(7); st%rl1 = rconst(8); st%a0 = rconst(9); st%a1 = rconst(10)
    st%icp = icp
    st%thl = thl
    st%thu = thu
    st%uzr_index = uzr_index
    st%uzr_value = uzr_value
    st%uzr_stop = uzr_stop

    call run_branch(prob, st, start_mode, ntst0, ncol0, t0, u0, par0, udot0, pardot0, label0, rec)

    run%status = rec%status
    run%message = rec%message
    run%ndim = ndim; run%npar = npar; run%nfpar = nfpar
    run%ntst = st%ntst; run%ncol = st%ncol; run%nnodes = st%ntst * st%ncol + 1
    run%npoints = rec%npoints
    run%nsol = rec%nsol
    run%nsteps = rec%nsteps; run%nnewton = rec%nnewton; run%nfactor = rec%nfactor
    if (rec%npoints > 0) then
       run%pt = rec%pt(1:rec%npoints); run%ty = rec%ty(1:rec%npoints)
       run%lab = rec%lab(1:rec%npoints); run%nit = rec%nit(1:rec%npoints)
       run%par = rec%par(:, 1:rec%npoints)
       run%l2norm = rec%l2norm(1:rec%npoints); run%step = rec%step(1:rec%npoints)
       run%umax = rec%umax(:, 1:rec%npoints); run%umin = rec%umin(:, 1:rec%npoints)
       run%ustart = rec%ustart(:, 1:rec%npoints); run%uend = rec%uend(:, 1:rec%npoints)
    end if
    if (rec%nsol > 0) then
       run%sol_lab = rec%sol_lab(1:rec%nsol); run%sol_ty = rec%sol_ty(1:rec%nsol)
       run%sol_pt = rec%sol_pt(1:rec%nsol)
       run%sol_t = rec%sol_t(:, 1:rec%nsol)
       run%sol_u = rec%sol_u(:, :, 1:rec%nsol)
       run%sol_par = rec%sol_par(:, 1:rec%nsol)
       run%sol_udot = rec%sol_udot(:, :, 1:rec%nsol)
       run%sol_pardot = rec%sol_pardot(:, 1:rec%nsol)
    end if
  end subroutine run_continuation

end module coathanger_api
