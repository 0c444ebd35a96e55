! The settings of one run, as they cross from Python: each integer and real
! setting by its AUTO name (api.f90 passes the names with the values), read
! here in one place; a missing or unknown name is an error. The defaults
! live in Python's options table (coathanger/options.py) only: settings_t
! has none. check_settings refuses, before anything is allocated, every value
! the engine cannot run with (the Python side checks them first, with file
! and line; this is the engine's own guard). tools/check_options.py parses
! settings_t, the take_int/take_real calls and check_settings' conditions
! at build time and compares them with the table: keep their forms.
module settings
  use coathanger_kinds, only: dp
  use, intrinsic :: ieee_arithmetic, only: ieee_is_finite
  implicit none
  private

  type, public :: settings_t
     integer :: ntst, ncol, iad, isp, ilp, nmx, npr, itnw, nwtn, iads, itmx
     integer :: ips                     ! 1: algebraic equilibria, 4: BVP (AUTO's IPS)
     ! Stop at the n-th BP / LP (0: never); from STOP = ['BP3', ...] in Python.
     integer :: stop_bp, stop_lp
     ! Eigenvalues of a BVP's linearisation computed at every point (nearest
     ! 0; 0: no spectrum, no stability, no HB/HH events). Equilibria (IPS=1)
     ! always have all of F_u's and refuse NEIG > 0.
     integer :: neig
     real(dp) :: ds, dsmin, dsmax, epsl, epsu, epss, rl0, rl1, a0, a1
     integer, allocatable :: icp(:)
     real(dp), allocatable :: thl(:), thu(:)
     integer, allocatable :: uzr_index(:), uzr_stop(:)
     real(dp), allocatable :: uzr_value(:)
  end type settings_t

  ! The most memory a run's workspace may take (bytes): a larger NTST*NCOL*NDIM
  ! is refused before allocating instead of failing inside the allocation.
  real(dp), parameter, public :: max_workspace_bytes = 2.0_dp**31

  integer, parameter :: name_len = 16

  public :: settings_from_names, check_settings, workspace_bytes

contains

  ! st's integer and real settings from (names, values): names a blank-separated
  ! list, one name per value.
  subroutine settings_from_names(st, int_names, ivalues, real_names, rvalues, ok, message)
    type(settings_t), intent(inout) :: st
    character(len=*), intent(in) :: int_names, real_names
    integer, intent(in) :: ivalues(:)
    real(dp), intent(in) :: rvalues(:)
    logical, intent(out) :: ok
    character(len=*), intent(out) :: message
    character(len=name_len), allocatable :: inames(:), rnames(:)
    logical, allocatable :: iused(:), rused(:)
    integer :: k
    ok = .true.
    message = ''
    call split_words(int_names, inames)
    call split_words(real_names, rnames)
    if (size(inames) /= size(ivalues) .or. size(rnames) /= size(rvalues)) then
       call refuse('the setting names and values differ in number')
       return
    end if
    allocate(iused(size(inames)), rused(size(rnames)))
    iused = .false.; rused = .false.
    call take_int('NTST', st%ntst); call take_int('NCOL', st%ncol)
    call take_int('IAD', st%iad); call take_int('ISP', st%isp); call take_int('ILP', st%ilp)
    call take_int('NMX', st%nmx); call take_int('NPR', st%npr)
    call take_int('ITNW', st%itnw); call take_int('NWTN', st%nwtn)
    call take_int('IADS', st%iads); call take_int('ITMX', st%itmx)
    call take_int('IPS', st%ips)
    call take_int('STOP_BP', st%stop_bp); call take_int('STOP_LP', st%stop_lp)
    call take_int('NEIG', st%neig)
    call take_real('DS', st%ds); call take_real('DSMIN', st%dsmin); call take_real('DSMAX', st%dsmax)
    call take_real('EPSL', st%epsl); call take_real('EPSU', st%epsu); call take_real('EPSS', st%epss)
    call take_real('RL0', st%rl0); call take_real('RL1', st%rl1)
    call take_real('A0', st%a0); call take_real('A1', st%a1)
    if (.not. ok) return
    do k = 1, size(inames)
       if (.not. iused(k)) call refuse('unknown integer setting '//trim(inames(k)))
    end do
    do k = 1, size(rnames)
       if (.not. rused(k)) call refuse('unknown real setting '//trim(rnames(k)))
    end do
  contains
    subroutine take_int(name, dest)
      character(len=*), intent(in) :: name
      integer, intent(out) :: dest
      integer :: j
      dest = 0
      j = find(inames, name)
      if (j == 0) then
         call refuse('integer setting '//name//' not given')
      else
         dest = ivalues(j)
         iused(j) = .true.
      end if
    end subroutine take_int
    subroutine take_real(name, dest)
      character(len=*), intent(in) :: name
      real(dp), intent(out) :: dest
      integer :: j
      dest = 0.0_dp
      j = find(rnames, name)
      if (j == 0) then
         call refuse('real setting '//name//' not given')
      else
         dest = rvalues(j)
         rused(j) = .true.
      end if
    end subroutine take_real
    subroutine refuse(why)
      character(len=*), intent(in) :: why
      if (ok) message = why
      ok = .false.
    end subroutine refuse
  end subroutine settings_from_names

  pure integer function find(names, name)
    character(len=*), intent(in) :: names(:), name
    integer :: j
    find = 0
    do j = 1, size(names)
       if (names(j) == name) then
          find = j
          return
       end if
    end do
  end function find

  pure subroutine split_words(text, words)
    character(len=*), intent(in) :: text
    character(len=name_len), allocatable, intent(out) :: words(:)
    integer :: i, n, start
    logical :: inword
    n = 0
    inword = .false.
    do i = 1, len(text)
       if (text(i:i) /= ' ' .and. .not. inword) n = n + 1
       inword = text(i:i) /= ' '
    end do
    allocate(words(n))
    n = 0
    inword = .false.
    start = 1
    do i = 1, len(text) + 1
       if (i <= len(text)) then
          if (text(i:i) /= ' ') then
             if (.not. inword) start = i
             inword = .true.
             cycle
          end if
       end if
       if (inword) then
          n = n + 1
          words(n) = text(start:i - 1)
       end if
       inword = .false.
    end do
  end subroutine split_words

  ! Bytes the run's workspace takes up front: the bordered system (per
  ! interval its collocation block, elimination panel and dense-row parts),
  ! the residuals, corrections and the points kept (values and tangents at
  ! every node). Real arithmetic: the product must not overflow an integer.
  pure real(dp) function workspace_bytes(ndim, nbc, nint, nfpar, ntst, ncol)
    integer, intent(in) :: ndim, nbc, nint, nfpar, ntst, ncol
    real(dp) :: n, c, f, d, per_interval
    n = real(ndim, dp); c = real(ncol, dp); f = real(nfpar, dp); d = real(nint + 1, dp)
    per_interval = c * n * ((c + 1.0_dp) * n + f) + 2.0_dp * n * (3.0_dp * n + f) &
         + d * c * n + 24.0_dp * c * n
    workspace_bytes = 8.0_dp * (real(ntst, dp) * per_interval + (2.0_dp * n + f)**2 &
         + real(nbc, dp) * (2.0_dp * n + f))
  end function workspace_bytes

  ! The engine's own guard on everything it is given (message names the key).
  subroutine check_settings(st, ndim, nbc, nint, npar, ntst0, ncol0, t0, u0, par0, ok, message)
    type(settings_t), intent(in) :: st
    integer, intent(in) :: ndim, nbc, nint, npar, ntst0, ncol0
    real(dp), intent(in) :: t0(:), u0(:,:), par0(:)
    logical, intent(out) :: ok
    character(len=*), intent(out) :: message
    integer :: nfpar
    ok = .true.
    message = ''
    nfpar = size(st%icp)
    if (st%ncol < 2 .or. st%ncol > 7) then
       call refuse_int('NCOL', st%ncol, 'must be between 2 and 7')
    else if (st%ntst < 1) then
       call refuse_int('NTST', st%ntst, 'must be at least 1')
    else if (workspace_bytes(ndim, nbc, nint, nfpar, st%ntst, st%ncol) > max_workspace_bytes) then
       write (message, '(a,i0,a,i0,a,i0,a,es9.2,a,es9.2,a)') 'NTST = ', st%ntst, ' with NCOL = ', &
            st%ncol, ' and NDIM = ', ndim, ' needs ', &
            workspace_bytes(ndim, nbc, nint, nfpar, st%ntst, st%ncol), ' bytes, more than the ', &
            max_workspace_bytes, ' a run may take'
       ok = .false.
    else if (st%itnw < 1) then
       call refuse_int('ITNW', st%itnw, 'must be at least 1')
    else if (st%nwtn < 0) then
       call refuse_int('NWTN', st%nwtn, 'must be at least 0')
    else if (st%itmx < 0) then
       call refuse_int('ITMX', st%itmx, 'must be at least 0')
    else if (st%nmx < 1) then
       call refuse_int('NMX', st%nmx, 'must be at least 1')
    else if (st%npr < 0) then
       call refuse_int('NPR', st%npr, 'must be at least 0')
    else if (st%iad < 0) then
       call refuse_int('IAD', st%iad, 'must be at least 0')
    else if (st%iads < 0) then
       call refuse_int('IADS', st%iads, 'must be at least 0')
    else if (st%neig < 0) then
       call refuse_int('NEIG', st%neig, 'must be at least 0')
    else if (st%stop_bp < 0 .or. st%stop_lp < 0) then
       message = 'the STOP counts must be at least 0'
       ok = .false.
    else if (.not. ieee_is_finite(st%ds) .or. st%ds == 0.0_dp) then
       call refuse_real('DS', st%ds, 'must be a finite number other than 0')
    else if (.not. ieee_is_finite(st%dsmin) .or. .not. st%dsmin > 0.0_dp) then
       call refuse_real('DSMIN', st%dsmin, 'must be a finite number > 0')
    else if (.not. ieee_is_finite(st%dsmax) .or. .not. st%dsmax >= st%dsmin) then
       call refuse_real('DSMAX', st%dsmax, 'must be a finite number >= DSMIN')
    else if (abs(st%ds) < st%dsmin .or. abs(st%ds) > st%dsmax) then
       call refuse_real('DS', st%ds, 'needs DSMIN <= |DS| <= DSMAX')
    else if (.not. ieee_is_finite(st%epsl) .or. .not. st%epsl > 0.0_dp) then
       call refuse_real('EPSL', st%epsl, 'must be a finite number > 0')
    else if (.not. ieee_is_finite(st%epsu) .or. .not. st%epsu > 0.0_dp) then
       call refuse_real('EPSU', st%epsu, 'must be a finite number > 0')
    else if (.not. ieee_is_finite(st%epss) .or. .not. st%epss > 0.0_dp) then
       call refuse_real('EPSS', st%epss, 'must be a finite number > 0')
    else if (.not. (ieee_is_finite(st%rl0) .and. ieee_is_finite(st%rl1) .and. st%rl0 < st%rl1)) then
       message = 'need finite RL0 < RL1'
       ok = .false.
    else if (.not. (ieee_is_finite(st%a0) .and. ieee_is_finite(st%a1) .and. st%a0 < st%a1)) then
       message = 'need finite A0 < A1'
       ok = .false.
    else if (.not. all(ieee_is_finite(st%thl)) .or. .not. all(ieee_is_finite(st%thu))) then
       message = 'the THL and THU weights must be finite'
       ok = .false.
    else if (.not. all(ieee_is_finite(st%uzr_value))) then
       message = 'the UZR and UZSTOP values must be finite'
       ok = .false.
    else if (any(st%uzr_index < 1) .or. any(st%uzr_index > npar)) then
       message = 'a UZR index is outside 1..NPAR'
       ok = .false.
    else if (nfpar /= nbc + nint + 1 - ndim) then
       write (message, '(a,i0,a,i0,a)') 'ICP has ', nfpar, ' free parameters; NBC + NINT - NDIM + 1 = ', &
            nbc + nint + 1 - ndim, ' are needed'
       ok = .false.
    else if (any(st%icp < 1) .or. any(st%icp > npar)) then
       message = 'an ICP index is outside 1..NPAR'
       ok = .false.
    else if (ncol0 < 1 .or. ntst0 < 1) then
       message = 'the starting solution has no mesh'
       ok = .false.
    else if (.not. all(ieee_is_finite(t0)) .or. any(t0(2:) <= t0(:ntst0))) then
       message = 'the starting solution''s mesh is not increasing'
       ok = .false.
    else if (.not. all(ieee_is_finite(u0)) .or. .not. all(ieee_is_finite(par0))) then
       message = 'the starting solution or its parameters are not finite (NaN or Inf)'
       ok = .false.
    end if
  contains
    subroutine refuse_int(key, value, why)
      character(len=*), intent(in) :: key, why
      integer, intent(in) :: value
      write (message, '(a,a,i0,a,a)') key, ' = ', value, ': ', why
      ok = .false.
    end subroutine refuse_int
    subroutine refuse_real(key, value, why)
      character(len=*), intent(in) :: key, why
      real(dp), intent(in) :: value
      write (message, '(a,a,es12.5,a,a)') key, ' = ', value, ': ', why
      ok = .false.
    end subroutine refuse_real
  end subroutine check_settings

end module settings
