"""The first Lyapunov coefficient l1 of a Hopf point of equilibria: its criticality.

Kuznetsov's invariant formula (Elements of Applied Bifurcation Theory, 3rd
ed., section 3.5; the n-dimensional form of section 5.4): with A = f_u at
the Hopf point, A q = i w q, A^T p = -i w p, <p, q> = 1 (<a, b> = conj(a)^T b)
and <q, q> = 1 (the normalisation of Kuznetsov's numerical normal forms,
SIAM J. Numer. Anal. 36, 1999), B and C the second
and third derivatives of f in u (multilinear forms),

    l1 = Re <p, C(q, q, conj q) + 2 B(q, h11) + B(conj q, h20)> / (2 w),
    h11 = -A^-1 B(q, conj q),   h20 = (2 i w I - A)^-1 B(q, q).

l1 < 0: the Hopf point is supercritical (stable small cycles on the side
where the equilibrium is unstable); l1 > 0: subcritical. Its value depends
on the normalisation of q (it scales with |q|^2): for the planar normal form
x' = mu x - w y + s x r^2, y' = w x + mu y + s y r^2 it is 2 s / w (with
z = x + i y, i.e. |q|^2 = 1/2, it would be s / w; tools that report the
coefficient c1 of z|z|^2 itself give w l1 in their normalisation).

A is the compiled Jacobian; B and C come from the model's symbolic f
(:meth:`coathanger.symbolic.Model.multilinear_forms`), so the coefficient
of a built-in problem needs sympy: it is computed only when asked for
(``Solution.lyapunov``, and ``save()`` at an HB of equilibria), once per
solution. Generated Fortran routines would spare that, but would add the
third derivatives of every problem, the rod's too, to the extension for a
number wanted once per Hopf point.
"""

from __future__ import annotations

import numpy as np

__all__ = ["first_lyapunov_coefficient"]


def first_lyapunov_coefficient(problem, u, par) -> float:
    """The first Lyapunov coefficient l1 at the Hopf point (u, par) of ``problem``.

    Parameters
    ----------
    problem : CompiledProblem
        The problem (NBC = NINT = 0): its compiled F_u and its model's f.
    u : array (ndim,)
        The equilibrium.
    par : array (npar,) or longer
        The parameters (the first ``problem.npar`` are used).

    Returns
    -------
    float
        l1 (normalisation <q, q> = <p, q> = 1, see the module); NaN where it
        is not defined: F_u has no complex pair (a neutral saddle) or is
        singular (a Bogdanov-Takens point: A^-1 does not exist).
    """
    u = np.asarray(u, float)
    par = np.asarray(par, float)[:problem.npar]
    _, a = problem.eval_func(u, par, ijac=1)
    a = np.asarray(a, float)
    lam, right = np.linalg.eig(a)
    pairs = [k for k in range(len(lam)) if lam[k].imag > 0]
    if not pairs:
        return float("nan")
    k = min(pairs, key=lambda j: abs(lam[j].real))
    w = float(lam[k].imag)
    q = right[:, k] / np.linalg.norm(right[:, k])
    # conj(p): the left eigenvector of A for i w, scaled so that <p, q> = 1
    lam_t, left = np.linalg.eig(a.T)
    pbar = left[:, int(np.argmin(abs(lam_t - lam[k])))]
    pbar = pbar / (pbar @ q)
    n = len(u)
    if np.linalg.cond(a) > 1.0 / (n * np.finfo(float).eps):
        return float("nan")
    form_b, form_c = problem.model.multilinear_forms()
    qbar = q.conj()
    h11 = -np.linalg.solve(a, form_b(u, par, q, qbar).real)
    h20 = np.linalg.solve(2j * w * np.eye(n) - a, form_b(u, par, q, q))
    g = form_c(u, par, q, q, qbar) + 2.0 * form_b(u, par, q, h11) + form_b(u, par, qbar, h20)
    return float((pbar @ g).real / (2.0 * w))
