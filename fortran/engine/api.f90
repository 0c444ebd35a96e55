! The engine's face to Python (wrapped by f90wrap, with branch_record.f90 for
! the type of the record). Inputs arrive by argument; every output lands in a
! continuation_run value.
module coathanger_api
  use coathanger_kinds, only: dp
  use iso_c_binding, only: c_intptr_t
  use problem_interface, only: problem_t, problem_from_addresses, period_index
  use settings, only: settings_t, settings_from_names, workspace_bytes, max_workspace_bytes
  use branch_record, only: branch_record_t, status_input
  use continuation, only: run_branch
  use spectrum, only: linear_problem_t, linear_problem_from_addresses
  implicit none
  private

  ! What a run gives back: how it ended, its mesh, and the record itself
  ! (branch_record.f90: the points and stored solutions, its arrays grown
  ! past npoints and nsol; Python reads the first npoints / nsol).
  type, public :: continuation_run
     integer :: status = 0
     character(len=512) :: message = ''
     integer :: ndim = 0, npar = 0, nfpar = 0
     integer :: ntst = 0, ncol = 0, nnodes = 0
     type(branch_record_t) :: record
  end type continuation_run

  public :: run_continuation, workspace_estimate

contains

  ! The integer settings by name: int_names lists ivalues' names, blank
  ! separated (NTST NCOL ...); real_names those of rvalues (settings.f90).
  ! npar: the parameters of the run (for IPS=2 at least 11, PAR(11) the
  ! period); model_npar: those the problem's routines take (<= npar).
  subroutine run_continuation(run, func_addr, bcnd_addr, icnd_addr, ndim, nbc, nint, npar, &
       model_npar, nfpar, icp, int_names, ivalues, real_names, rvalues, thl, thu, nuzr, uzr_index, uzr_value, &
       uzr_stop, start_mode, ntst0, ncol0, nnodes0, t0, u0, par0, udot0, pardot0, label0, cancel, &
       lin_ode_addr, lin_bc_addr, lin_ic_addr, lin_npar, nlin, lin_nbc, lin_nq, ic_reference)
    type(continuation_run), intent(inout) :: run
    integer(kind=8), intent(in) :: func_addr, bcnd_addr, icnd_addr
    integer, intent(in) :: ndim, nbc, nint, npar, model_npar, nfpar
    integer, intent(in) :: icp(nfpar)
    character(len=*), intent(in) :: int_names, real_names
    integer, intent(in) :: ivalues(:)
    real(dp), intent(in) :: rvalues(:)
    real(dp), intent(in) :: thl(npar), thu(ndim)
    integer, intent(in) :: nuzr
    integer, intent(in) :: uzr_index(nuzr), uzr_stop(nuzr)
    real(dp), intent(in) :: uzr_value(nuzr)
    integer, intent(in) :: start_mode, ntst0, ncol0, nnodes0
    real(dp), intent(in) :: t0(ntst0 + 1), u0(ndim, nnodes0), par0(npar)
    real(dp), intent(in) :: udot0(ndim, nnodes0), pardot0(nfpar)
    integer, intent(in) :: label0
    ! cancel(1) /= 0 (set by Python from another thread) ends the run
    ! before its next step, keeping the branch so far.
    integer, intent(in) :: cancel(1)
    ! The problem's linearisation (spectrum.f90), all addresses 0 if it declares none.
    integer(kind=8), intent(in) :: lin_ode_addr, lin_bc_addr, lin_ic_addr
    integer, intent(in) :: lin_npar, nlin, lin_nbc, lin_nq
    ! /= 0: the problem's integral conditions take the reference solution
    ! (the last accepted one) after the states, icnd's u(2 ndim); IPS=2 only
    integer, intent(in), optional :: ic_reference
    integer :: icref
    type(linear_problem_t) :: lp
    logical :: has_lin
    type(problem_t) :: prob
    type(settings_t) :: st
    type(branch_record_t) :: empty
    logical :: ok

    run%record = empty     ! a run value given twice starts from nothing
    icref = 0
    if (present(ic_reference)) icref = ic_reference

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
    if (model_npar < 1 .or. model_npar > npar) then
       run%status = status_input
       run%message = 'the problem''s parameter count must be between 1 and NPAR'
       return
    end if
    call problem_from_addresses(prob, int(func_addr, c_intptr_t), int(bcnd_addr, c_intptr_t), &
         int(icnd_addr, c_intptr_t), ndim, nbc, nint, npar)
    prob%npar_model = model_npar
    call settings_from_names(st, int_names, ivalues, real_names, rvalues, ok, run%message)
    if (.not. ok) then
       run%status = status_input
       return
    end if
    st%icp = icp
    st%thl = thl
    st%thu = thu
    st%uzr_index = uzr_index
    st%uzr_value = uzr_value
    st%uzr_stop = uzr_stop
    if (st%ips == 1) then
       ! Equilibria: the exact embedding as a BVP (problem.f90), NBC = NDIM.
       prob%algebraic = .true.
       prob%nbc = ndim
    else if (st%ips == 2) then
       ! Periodic orbits of u' = f (periodic.f90): NBC = NDIM, NINT = 1. With
       ! conditions of its own (NBC < NDIM), the orbit is the first NDIM - NBC
       ! components and the problem's conditions follow the orbit's.
       if (nbc < 0 .or. nint < 0 .or. nbc >= ndim .or. (nbc == 0 .and. nint /= 0)) then
          run%status = status_input
          run%message = 'periodic orbits (IPS=2) are of a problem u'' = f(u, p) without boundary or '// &
               'integral conditions (NBC = NINT = 0), or of an extended one with NBC < NDIM'
          return
       end if
       if (npar < period_index) then
          run%status = status_input
          run%message = 'periodic orbits (IPS=2) need NPAR >= 11: PAR(11) is the period'
          return
       end if
       prob%periodic = .true.
       prob%nphase = ndim - nbc
       prob%nbc_model = nbc
       prob%nint_model = nint
       prob%nbc = ndim
       prob%nint = 1 + nint
       prob%ic_reference = icref /= 0 .and. nint > 0
    end if
    if (icref /= 0 .and. .not. prob%periodic) then
       run%status = status_input
       run%message = 'integral conditions against the last solution are for periodic orbits (IPS=2) '// &
            'with conditions of their own'
       return
    end if
    if (st%ips /= 1 .and. st%ips /= 2 .and. st%ips /= 4) then
       run%status = status_input
       write (run%message, '(a,i0,a)') 'IPS = ', st%ips, ' is not a problem type of the engine (1, 2 or 4)'
       return
    end if

    has_lin = lin_ode_addr /= 0 .and. lin_bc_addr /= 0 .and. lin_ic_addr /= 0
    if (has_lin) then
       if (nlin < 1 .or. lin_nbc < 0 .or. lin_nq < 0 .or. lin_nbc + lin_nq /= nlin) then
          run%status = status_input
          run%message = 'the linearisation needs NBC + NQ = NLIN >= 1 conditions'
          return
       end if
       call linear_problem_from_addresses(lp, int(lin_ode_addr, c_intptr_t), int(lin_bc_addr, c_intptr_t), &
            int(lin_ic_addr, c_intptr_t), ndim, lin_npar, nlin, lin_nbc, lin_nq)
    end if
    call run_branch(prob, st, start_mode, ntst0, ncol0, t0, u0, par0, udot0, pardot0, label0, &
         cancel, run%record, lp, has_lin)
    run%status = run%record%status
    run%message = run%record%message
    run%ndim = ndim; run%npar = npar; run%nfpar = nfpar
    run%ntst = st%ntst; run%ncol = st%ncol; run%nnodes = st%ntst * st%ncol + 1
  end subroutine run_continuation

  ! What a run's workspace takes (bytes) and the most it may take: Python
  ! refuses a too large NTST with the file and line before calling the engine.
  subroutine workspace_estimate(ndim, nbc, nint, nfpar, ntst, ncol, bytes, limit)
    integer, intent(in) :: ndim, nbc, nint, nfpar, ntst, ncol
    real(dp), intent(out) :: bytes, limit
    bytes = workspace_bytes(ndim, nbc, nint, nfpar, ntst, ncol)
    limit = max_workspace_bytes
  end subroutine workspace_estimate

end module coathanger_api
