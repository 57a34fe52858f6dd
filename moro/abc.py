"""Predefined SymPy symbols for robot models.

Joint variables ``q1..q9`` are ``dynamicsymbols`` (``q_1(t)``), so they can be differentiated
with respect to time; ``qd1..qd9`` and ``qdd1..qdd9`` are their first and second derivatives.
Geometric and dynamic symbols (``l1``, ``m1``, ``alpha1``, ... up to index 9) are real
``Symbol``\\ s. ``available_symvars`` lists the compatible set: indices 1 to 6 only.
"""

from sympy import Symbol

from moro._model.joint_variables import TIME, joint_variable

_INDICES = range(1, 10)  # q1..q9: a 7-joint arm needs no dynamicsymbols of its own
_GREEK = [
    "alpha",
    "beta",
    "gamma",
    "delta",
    "epsilon",
    "zeta",
    "eta",
    "theta",
    "iota",
    "kappa",
    "mu",
    "nu",
    "xi",
    "omicron",
    "rho",
    "sigma",
    "tau",
    "upsilon",
    "phi",
    "chi",
    "psi",
    "omega",
]

t = TIME
g = Symbol("g")

q1, q2, q3, q4, q5, q6, q7, q8, q9 = _JOINTS = tuple(joint_variable(f"q_{i}") for i in _INDICES)
qd1, qd2, qd3, qd4, qd5, qd6, qd7, qd8, qd9 = (q.diff(t) for q in _JOINTS)
qdd1, qdd2, qdd3, qdd4, qdd5, qdd6, qdd7, qdd8, qdd9 = (q.diff(t, 2) for q in _JOINTS)


def _real_family(name_format: str) -> tuple[Symbol, ...]:
    """Nine real symbols named by ``name_format.format(i)`` for i = 1..9."""
    return tuple(Symbol(name_format.format(i), real=True) for i in _INDICES)


theta1, theta2, theta3, theta4, theta5, theta6, theta7, theta8, theta9 = _real_family("theta_{}")
alpha1, alpha2, alpha3, alpha4, alpha5, alpha6, alpha7, alpha8, alpha9 = _real_family("alpha_{}")
l1, l2, l3, l4, l5, l6, l7, l8, l9 = _real_family("l_{}")
lc1, lc2, lc3, lc4, lc5, lc6, lc7, lc8, lc9 = _real_family("l_c{}")
d1, d2, d3, d4, d5, d6, d7, d8, d9 = _real_family("d_{}")
m1, m2, m3, m4, m5, m6, m7, m8, m9 = _real_family("m_{}")
a1, a2, a3, a4, a5, a6, a7, a8, a9 = _real_family("a_{}")
tau1, tau2, tau3, tau4, tau5, tau6, tau7, tau8, tau9 = _real_family("tau_{}")

(
    alpha,
    beta,
    gamma,
    delta,
    epsilon,
    zeta,
    eta,
    theta,
    iota,
    kappa,
    mu,
    nu,
    xi,
    omicron,
    rho,
    sigma,
    tau,
    upsilon,
    phi,
    chi,
    psi,
    omega,
) = (Symbol(name, real=True) for name in _GREEK)

available_symvars = [
    g,
    t,
    q1,
    q2,
    q3,
    q4,
    q5,
    q6,
    qd1,
    qd2,
    qd3,
    qd4,
    qd5,
    qd6,
    qdd1,
    qdd2,
    qdd3,
    qdd4,
    qdd5,
    qdd6,
    theta1,
    theta2,
    theta3,
    theta4,
    theta5,
    theta6,
    alpha1,
    alpha2,
    alpha3,
    alpha4,
    alpha5,
    alpha6,
    l1,
    l2,
    l3,
    l4,
    l5,
    l6,
    lc1,
    lc2,
    lc3,
    lc4,
    lc5,
    lc6,
    d1,
    d2,
    d3,
    d4,
    d5,
    d6,
    m1,
    m2,
    m3,
    m4,
    m5,
    m6,
    a1,
    a2,
    a3,
    a4,
    a5,
    a6,
    alpha,
    beta,
    gamma,
    delta,
    epsilon,
    zeta,
    eta,
    theta,
    iota,
    kappa,
    mu,
    nu,
    xi,
    omicron,
    rho,
    sigma,
    tau,
    upsilon,
    phi,
    chi,
    psi,
    omega,
]
