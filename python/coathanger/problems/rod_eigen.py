"""The rod's eigenvalue systems of the paper's homotopy (Section 5.3).

``rod_eig30``: the 18 rod states and the imaginary part of the eigenfunction
(12: x^t, alpha, F^t, m, each ``_i``) for lam = i lam_i; ``rod_eig42``: the
same and the real part (``_r``) for lam = lam_r + i lam_i.  Parameters: the
rod's 10, then lam_r, lam_i, nu_r, nu_i (slots 11-14; rod_eig30 names only
lam_i and nu_i).  Built from :func:`coathanger.rod.linearisation.linearisation`
by :mod:`coathanger.symbolic.eigensystem`; the measures are
nu = int exp(z) (x^t + y^t + alpha_3) ds: every family of the unperturbed rod
(x^t = sin(n pi s); the y family; torsion alpha_3 = sin(n pi s)) has a
non-zero one, since int exp(s) sin(n pi s) ds != 0 for every n (a constant
weight misses every even mode).

``rod_eig30q``: rod_eig30 with the quadratic measure nu_i = int v_i.v_i ds,
which no eigenfunction has 0 (the linear one passes 0 along the
Hamiltonian-Hopf locus H12: docs/loci.md); started from a rod_eig30 solution
rescaled (:func:`coathanger.rod.hh_loci.to_quadratic`).
"""

# sympy is imported where a model is built, not here (coathanger.problems).

#: the perturbation components the measures weight (by exp(z))
WEIGHTED = ("xt", "yt", "alpha3")


def weight(u, p, vnames):
    """The measures' weight: exp(z) on x^t, y^t, alpha_3, zero on the other components.

    Parameters
    ----------
    u : SymbolSet
        The rod's states.
    p : SymbolSet
        The parameters.
    vnames : sequence of str
        Names of the perturbation's components.

    Returns
    -------
    list of sympy.Expr, length len(vnames)
    """
    import sympy
    e = sympy.exp(u.z)
    return [e if v in WEIGHTED else 0 for v in vnames]


def linearisation():
    """The rod's linearisation (:func:`coathanger.rod.linearisation.linearisation`).

    Returns
    -------
    coathanger.symbolic.linear.Linearisation
    """
    from ..rod.linearisation import linearisation as lin
    return lin("rod")


def model30():
    """``rod_eig30``: the rod and the imaginary part of an eigenfunction at lam = i lam_i.

    Returns
    -------
    coathanger.symbolic.model.Model
    """
    from ..symbolic.eigensystem import imaginary_system
    lin = linearisation()
    return imaginary_system(lin, weight=lambda u, p: weight(u, p, lin.vnames), name="rod_eig30")


def model30q():
    """``rod_eig30q``: rod_eig30 with the quadratic measure nu_i = int v_i.v_i ds.

    Returns
    -------
    coathanger.symbolic.model.Model
    """
    from ..symbolic.eigensystem import imaginary_system
    return imaginary_system(linearisation(), measure="quadratic", name="rod_eig30q")


def model42():
    """``rod_eig42``: the rod and both parts of an eigenfunction at lam = lam_r + i lam_i.

    Returns
    -------
    coathanger.symbolic.model.Model
    """
    from ..symbolic.eigensystem import complex_system
    lin = linearisation()
    return complex_system(lin, weight=lambda u, p: weight(u, p, lin.vnames), name="rod_eig42")


def linearisation_of(model):
    """The linearisation of the rod's Model ``model`` (``rod`` or ``rod_int``).

    Parameters
    ----------
    model : coathanger.symbolic.model.Model

    Returns
    -------
    coathanger.symbolic.linear.Linearisation
    """
    from ..rod.linearisation import linearisation as lin
    return lin(model)


#: the rod's eigen-systems as built-in problems (coathanger.problems.BUILTIN), the
#: rod's linearisations (coathanger.problems.LINEARISATIONS), and the complex
#: eigen-system in which ISW = 2 at an HB continues the rod's Hopf points
#: (coathanger.problems.HOPF_SYSTEMS)
MODELS = {"rod_eig30": model30, "rod_eig30q": model30q, "rod_eig42": model42}
LINEARISATIONS = {"rod": linearisation_of, "rod_int": linearisation_of}
HOPF_SYSTEMS = {"rod": "rod_eig42"}
