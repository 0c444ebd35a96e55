! A/B of the condensation panel (m = NCOL NDIM, n = (NCOL-1) NDIM, 2 NDIM + 1 rest columns):
! one dgetrf of the panel then dlaswp/dtrsm/dgemm on the rest (nb = 0, the old
! eliminate_panel) against the blocked LU whose block updates include the rest
! columns (nb = 4..32, the new one), interleaved in one process, CPU time, best of 5.
! gfortran -O3 panel_blocking.f90 -llapack -lblas; ./a.out NDIM NCOL NREP
program fused
  implicit none
  integer, parameter :: dp = kind(1.0d0)
  integer :: ndim, ncol, nrep, m, n, ny, nd, r, k, info, i, nb, nc
  character(len=32) :: arg
  real(dp), allocatable :: w0(:,:), w(:,:), wref(:,:)
  integer, allocatable :: ipiv(:), ipref(:)
  real(dp) :: t0, t1, best(0:6)
  integer :: nbs(0:6) = [0, 4, 8, 12, 16, 24, 32]
  call get_command_argument(1, arg); read (arg, *) ndim
  call get_command_argument(2, arg); read (arg, *) ncol
  call get_command_argument(3, arg); read (arg, *) nrep
  m = ncol * ndim; n = (ncol - 1) * ndim; ny = 2 * ndim + 1; nd = 1; nc = n + ny
  allocate(w0(m, nc), w(m, nc), wref(m, nc), ipiv(n), ipref(n))
  call random_number(w0)
  do i = 1, n
     w0(i, i) = w0(i, i) + 0.1_dp
  end do
  best = huge(1.0_dp)
  do r = 1, 5
     do i = 0, 6
        nb = nbs(i)
        call cpu_time(t0)
        do k = 1, nrep
           w = w0
           call elim(w, nb)
        end do
        call cpu_time(t1)
        best(i) = min(best(i), (t1 - t0) / nrep)
        if (i == 0) then
           wref = w; ipref = ipiv
        else if (r == 1) then
           if (any(ipiv /= ipref)) print *, 'pivots differ nb', nb
           if (maxval(abs(w - wref)) > 1e-10_dp * maxval(abs(wref))) print *, 'nb', nb, 'differs', maxval(abs(w - wref))
        end if
     end do
  end do
  ! copy time
  call cpu_time(t0)
  do k = 1, nrep
     w = w0
     call keep(w)
  end do
  call cpu_time(t1)
  write (*, '(i4, a, 7f9.2, a, f7.2)') ndim, ' us (current, nb=4,8,12,16,24,32):', (best - (t1 - t0) / nrep) * 1e6_dp, &
       '  copy', (t1 - t0) / nrep * 1e6_dp
contains
  subroutine keep(w)
    real(dp), intent(inout) :: w(:,:)
  end subroutine keep
  subroutine elim(w, nb)
    real(dp), intent(inout) :: w(m, nc)
    integer, intent(in) :: nb
    integer :: jb, b
    if (nb == 0) then
       call dgetrf(m, n, w, m, ipiv, info)
       call dlaswp(ny, w(1, n + 1), m, 1, n, ipiv, 1)
       call dtrsm('L', 'L', 'N', 'U', n, ny, 1.0_dp, w, m, w(1, n + 1), m)
       call dgemm('N', 'N', m - n, ny, n, -1.0_dp, w(n + 1, 1), m, w(1, n + 1), m, 1.0_dp, w(n + 1, n + 1), m)
       return
    end if
    do jb = 1, n, nb
       b = min(nb, n - jb + 1)
       call dgetrf(m - jb + 1, b, w(jb, jb), m, ipiv(jb), info)
       ipiv(jb:jb + b - 1) = ipiv(jb:jb + b - 1) + jb - 1
       if (jb > 1) call dlaswp(jb - 1, w, m, jb, jb + b - 1, ipiv, 1)
       call dlaswp(nc - jb - b + 1, w(1, jb + b), m, jb, jb + b - 1, ipiv, 1)
       call dtrsm('L', 'L', 'N', 'U', b, nc - jb - b + 1, 1.0_dp, w(jb, jb), m, w(jb, jb + b), m)
       call dgemm('N', 'N', m - jb - b + 1, nc - jb - b + 1, b, -1.0_dp, w(jb + b, jb), m, &
            w(jb, jb + b), m, 1.0_dp, w(jb + b, jb + b), m)
    end do
  end subroutine elim
end program fused
