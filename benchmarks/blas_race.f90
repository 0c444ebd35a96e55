! Is the BLAS/LAPACK safe to call from two threads at once? Two OpenMP threads
! each repeat one condensation panel (dgetrf, dlaswp, dtrsm, dgemm) on their own
! matrices and count the repeats that differ from their first result.
! gfortran -O2 -fopenmp blas_race.f90 -llapack -lblas; ./a.out M N 4
program race
  use omp_lib
  implicit none
  integer, parameter :: dp = kind(1.0d0)
  integer :: m, n, nr, nd, which, nrep
  character(len=32) :: arg
  real(dp), allocatable :: a0(:,:,:), r0(:,:,:), d0(:,:,:), aref(:,:,:), rref(:,:,:), dref(:,:,:)
  integer :: k, it, bad(0:1)
  call get_command_argument(1, arg); read (arg, *) m
  call get_command_argument(2, arg); read (arg, *) n
  call get_command_argument(3, arg); read (arg, *) which
  nrep = 100000
  nr = 5; nd = 1
  allocate(a0(m, n, 0:1), r0(m, nr, 0:1), d0(nd, n, 0:1), aref(m, n, 0:1), rref(m, nr, 0:1), dref(nd, nr, 0:1))
  call random_number(a0); call random_number(r0); call random_number(d0)
  do k = 0, 1
     call seq(a0(:,:,k), r0(:,:,k), d0(:,:,k), aref(:,:,k), rref(:,:,k), dref(:,:,k))
  end do
  bad = 0
  !$omp parallel num_threads(2) private(k, it)
  k = omp_get_thread_num()
  block
    real(dp) :: a(m, n), r(m, nr), dd(nd, nr)
    do it = 1, nrep
       call seq(a0(:,:,k), r0(:,:,k), d0(:,:,k), a, r, dd)
       if (any(a /= aref(:,:,k)) .or. any(r /= rref(:,:,k)) .or. any(dd /= dref(:,:,k))) bad(k) = bad(k) + 1
    end do
  end block
  !$omp end parallel
  print *, 'm n which', m, n, which, ' mismatches', bad
contains
  subroutine seq(ain, rin, din, a, r, drest)
    real(dp), intent(in) :: ain(m, n), rin(m, nr), din(nd, n)
    real(dp), intent(out) :: a(m, n), r(m, nr), drest(nd, nr)
    real(dp) :: dpan(nd, n)
    integer :: ipiv(n), info
    a = ain; r = rin; dpan = din; drest = 1.0_dp
    call dgetrf(m, n, a, m, ipiv, info)
    if (which == 0) return
    call dlaswp(nr, r, m, 1, n, ipiv, 1)
    if (which == 1) return
    call dtrsm('L', 'L', 'N', 'U', n, nr, 1.0_dp, a, m, r, m)
    if (which == 2) return
    call dgemm('N', 'N', m - n, nr, n, -1.0_dp, a(n + 1, 1), m, r, m, 1.0_dp, r(n + 1, 1), m)
    if (which == 3) return
    call dtrsm('R', 'U', 'N', 'N', nd, n, 1.0_dp, a, m, dpan, nd)
    call dgemm('N', 'N', nd, nr, n, -1.0_dp, dpan, nd, r, m, 1.0_dp, drest, nd)
  end subroutine seq
end program race
