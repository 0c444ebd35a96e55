! One interval's condensation as abd_solver.f90's eliminate_panel does it
! (dgetrf of the m x n interior panel, dlaswp + dtrsm + dgemm on the ny other
! columns, the nd dense rows by dtrsm + dgemm), and a square dgemm, timed by
! CPU time (minimum over repeats). Usage: condensation_panel NDIM NCOL [NREP]
! Prints: ndim ncol m n ny  panel_us panel_gflops  dgemm(n=m)_gflops  parts_us(getrf laswp trsm gemm dense)
program condensation_panel
  implicit none
  integer, parameter :: dp = kind(1.0d0)
  integer :: ndim, ncol, nrep, m, n, ny, nd, r, k, info, i
  character(len=32) :: arg
  real(dp), allocatable :: a0(:,:), a(:,:), rest0(:,:), rest(:,:), d0(:,:), dpan(:,:), drest(:,:)
  real(dp), allocatable :: ga(:,:), gb(:,:), gc(:,:)
  integer, allocatable :: ipiv(:)
  real(dp) :: t0, t1, best, bestg, parts(5), tp(6), fl, flg
  call get_command_argument(1, arg); read (arg, *) ndim
  call get_command_argument(2, arg); read (arg, *) ncol
  nrep = 2000
  if (command_argument_count() >= 3) then
     call get_command_argument(3, arg); read (arg, *) nrep
  end if
  m = ncol * ndim; n = (ncol - 1) * ndim; ny = 2 * ndim + 1; nd = 1
  allocate(a0(m, n), a(m, n), rest0(m, ny), rest(m, ny), d0(nd, n), dpan(nd, n), drest(nd, ny), ipiv(n))
  call random_number(a0); call random_number(rest0); call random_number(d0)
  do i = 1, n
     a0(i, i) = a0(i, i) + 2.0_dp
  end do
  best = huge(1.0_dp); parts = huge(1.0_dp)
  do r = 1, 5
     call cpu_time(t0)
     tp = 0.0_dp
     do k = 1, nrep
        a = a0; rest = rest0; dpan = d0; drest = 0.0_dp
        call cpu_time(tp(6))
        call dgetrf(m, n, a, m, ipiv, info)
        call cpu_time(t1); tp(1) = tp(1) + (t1 - tp(6)); tp(6) = t1
        call dlaswp(ny, rest, m, 1, n, ipiv, 1)
        call cpu_time(t1); tp(2) = tp(2) + (t1 - tp(6)); tp(6) = t1
        call dtrsm('L', 'L', 'N', 'U', n, ny, 1.0_dp, a, m, rest, m)
        call cpu_time(t1); tp(3) = tp(3) + (t1 - tp(6)); tp(6) = t1
        call dgemm('N', 'N', m - n, ny, n, -1.0_dp, a(n + 1, 1), m, rest, m, 1.0_dp, rest(n + 1, 1), m)
        call cpu_time(t1); tp(4) = tp(4) + (t1 - tp(6)); tp(6) = t1
        call dtrsm('R', 'U', 'N', 'N', nd, n, 1.0_dp, a, m, dpan, nd)
        call dgemm('N', 'N', nd, ny, n, -1.0_dp, dpan, nd, rest, m, 1.0_dp, drest, nd)
        call cpu_time(t1); tp(5) = tp(5) + (t1 - tp(6))
     end do
     call cpu_time(t1)
     ! the copies a = a0 ... are not counted: the sum of the parts
     best = min(best, sum(tp(1:5)) / nrep)
     parts = min(parts, tp(1:5) / nrep)
  end do
  ! flops as benchmarks/engine_scaling.py counts them (panel_flops)
  fl = real(m, dp) * n * n - real(n, dp)**3 / 3 + real(n, dp)**2 * ny + 2.0_dp * (m - n) * n * ny &
       + real(n, dp)**2 * nd + 2.0_dp * nd * n * ny
  ! a square dgemm of the panel's order m: the machine's rate at this size
  allocate(ga(m, m), gb(m, m), gc(m, m))
  call random_number(ga); call random_number(gb); gc = 0.0_dp
  bestg = huge(1.0_dp)
  do r = 1, 5
     call cpu_time(t0)
     do k = 1, max(1, nrep / 4)
        call dgemm('N', 'N', m, m, m, 1.0_dp, ga, m, gb, m, 0.0_dp, gc, m)
     end do
     call cpu_time(t1)
     bestg = min(bestg, (t1 - t0) / max(1, nrep / 4))
  end do
  flg = 2.0_dp * real(m, dp)**3
  write (*, '(5i5, f10.2, f8.2, f8.2, 5f9.2)') ndim, ncol, m, n, ny, best * 1e6_dp, fl / best * 1e-9_dp, &
       flg / bestg * 1e-9_dp, parts * 1e6_dp
end program condensation_panel
