"""Symbolic dynamics of a serial robot: CoM kinematics, energies, ``M``, ``C``, ``G``, equations of motion.

:class:`SymbolicDynamics` is a mixin of :class:`moro.core.Robot`. Conventions: the centre of mass
of link ``i`` is given in frame {i}, its inertia tensor about the centre of mass with axes of {i},
gravity as the acceleration vector in frame {0}; vectors and Jacobians are expressed in the world
frame, which is frame {0} unless the robot has a ``base`` (then, like ``robot.numeric()``, gravity is
taken in world axes). The model is ``τ = M(q) q̈ + C(q, q̇) q̇ + G(q)``.

``M`` and ``C`` are built in canonical product-to-sum trigonometric form (``cos(2*q2 + q3)``
rather than products of cosines, see :mod:`moro._symbolic.trig_polynomial`), which is reduced by
construction: no ``sin² + cos²`` pairs remain and no ``simplify`` runs. Potential energies and
``G`` keep the product form of the forward kinematics, which is already reduced. Exact input stays
exact, floats stay floats. Results are cached until a dynamic parameter or limit is set.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable

from sympy import (
    Eq,
    Expr,
    ImmutableMatrix,
    MatAdd,
    MatMul,
    Matrix,
    Rational,
    Symbol,
    expand_mul,
    numbered_symbols,
)

from moro._display.progress import ProgressBar
from moro._model.checks import check_index
from moro._symbolic.kinematics import sum_of_products_derivative
from moro._symbolic.lagrangian import InertiaTerms, JointSymbols, joint_symbols
from moro._symbolic.rnea import InverseDynamicsExpression, inverse_dynamics_program, numpy_function
from moro.abc import t

_CACHE = "symbolic_dynamics"


def tau_symbols(n: int) -> list[Symbol]:
    """Joint torque/force symbols ``tau_1 .. tau_n`` (real; equal to ``moro.abc.tau<i>``)."""
    return [Symbol(f"tau_{i}", real=True) for i in range(1, n + 1)]


class SymbolicDynamics:
    """Symbolic dynamics methods for a serial robot (mixin of :class:`moro.core.Robot`).

    The host class provides ``dof``, ``qs``, ``joint_types``, ``q_dot(i)``, ``dh_rows``,
    ``convention``, ``base``, ``R_i0(i)``, ``r_o(i)``, ``joint_axis(j)``, ``J_point(point, i)``,
    the dynamic parameters ``masses``, ``cm_positions``, ``inertia_tensors``, ``gravity``, and a
    dict ``_derived`` that it clears whenever a parameter changes.
    """

    # ------------------------------------------------------------------ internals
    def _cached(self, name: str, build: Callable):
        key = (_CACHE, name)
        if key not in self._derived:
            self._derived[key] = build()
        return self._derived[key]

    @property
    def _symbols(self) -> JointSymbols:
        def build():
            rates = self._rates()
            return joint_symbols(self.dh_rows, self.qs, rates, [rate.diff(t) for rate in rates])

        return self._cached("symbols", build)

    def _rates(self) -> list:
        return [self.q_dot(i) for i in range(1, self.dof + 1)]

    def _to_dummies(self) -> dict:
        """``q_i(t)``, ``q̇_i`` -> the plain dummies used for differentiation."""
        symbols, mapping = self._symbols, {}
        for k, (q, rate) in enumerate(zip(self.qs, self._rates())):
            if rate != 0:
                mapping[rate.diff(t)] = symbols.qdd[k]
                mapping[rate] = symbols.qd[k]
            mapping[q] = symbols.q[k]
        return mapping

    def _from_dummies(self) -> dict:
        """Inverse of :meth:`_to_dummies`; rates of static (``Symbol``) joints become 0."""
        return dict(self._symbols.to_variables)

    def _poly_to_sympy(self, poly) -> Expr:
        return self._symbols.algebra.to_sympy(poly)

    def _reduced(self, expression: Expr) -> Expr:
        """``expression`` (a polynomial in cos/sin of the joint angles) in canonical reduced form."""
        algebra = self._symbols.algebra
        return self._poly_to_sympy(algebra.convert(expression.xreplace(self._to_dummies())))

    def _warn_if_static(self, method: str) -> None:
        static = [str(q) for q, rate in zip(self.qs, self._rates()) if rate == 0]
        if static:
            warnings.warn(
                f"{method}: the joint variables {', '.join(static)} are not time-dependent (not "
                "functions of t), so their rates are taken as 0; use time-dependent joint variables "
                "such as moro.abc.q1 or sympy.physics.vector.dynamicsymbols",
                UserWarning,
                stacklevel=3,
            )

    def _link(self, i: int) -> int:
        return check_index(i, self.dof, "link")

    @property
    def _inertia_terms(self) -> InertiaTerms:
        return self._cached(
            "inertia_terms",
            lambda: InertiaTerms(
                self.dh_rows,
                self.convention,
                self._symbols,
                self.masses,
                self.cm_positions,
                self.inertia_tensors,
                on_link=self._progress_step,
            ),
        )

    def _progress_step(self) -> None:
        """One step of the progress bar of the running derivation, if one was asked for."""
        bar = getattr(self, "_progress_bar", None)
        if bar is not None:
            bar.update()

    def _with_progress(self, progress: bool, label: str, build: Callable):
        """Run ``build()`` under a progress bar of ``2 dof + 1`` steps (M by link, C by row, G)."""
        with ProgressBar(2 * self.dof + 1, f"{label} of {self}", progress) as bar:
            self._progress_bar = bar
            try:
                return build()
            finally:
                self._progress_bar = None

    # ------------------------------------------------------------------ link parameters and CoM kinematics
    def m(self, i: int):
        """Mass of link ``i`` (1-based)."""
        return self.masses[self._link(i) - 1]

    def I_cm(self, i: int) -> Matrix:
        """3x3 inertia tensor of link ``i`` about its centre of mass, axes of frame {i} (a copy)."""
        return self.inertia_tensors[self._link(i) - 1]

    def I_cm0(self, i: int) -> Matrix:
        """3x3 inertia tensor of link ``i`` about its centre of mass in world axes, ``R I Rᵀ``."""
        R, inertia = self.R_i0(self._link(i)), self.I_cm(i)
        return (R * inertia * R.T).applyfunc(self._reduced)

    def r_cm(self, i: int) -> Matrix:
        """3x1 position of the centre of mass of link ``i`` in the world frame."""
        cm = self.cm_positions[self._link(i) - 1]
        return (self.r_o(i) + self.R_i0(i) * cm).applyfunc(expand_mul)

    def J_cm_i(self, i: int) -> Matrix:
        """6xn geometric Jacobian of the centre of mass of link ``i`` (rows ``[v; w]``, world axes)."""
        cm = self.cm_positions[self._link(i) - 1]
        return Matrix(self._cached(("J_cm", i), lambda: ImmutableMatrix(self.J_point(cm, i))))

    def Jv_cm_i(self, i: int) -> Matrix:
        """3xn linear-velocity rows of :meth:`J_cm_i`."""
        return self.J_cm_i(i)[:3, :]

    def Jw_cm_i(self, i: int) -> Matrix:
        """3xn angular-velocity rows of :meth:`J_cm_i`."""
        return self.J_cm_i(i)[3:, :]

    def v_cm(self, i: int) -> Matrix:
        """3x1 velocity ``d r_cm(i)/dt`` of the centre of mass of link ``i``, world axes."""
        self._link(i)
        self._warn_if_static("v_cm")
        return (self.Jv_cm_i(i) * Matrix(self._rates())).applyfunc(expand_mul)

    def w(self, i: int) -> Matrix:
        """3x1 angular velocity of link ``i`` in world axes: ``Σ q̇_k z_k`` over revolute ``k <= i``."""
        self._link(i)
        self._warn_if_static("w")
        return sum((self._joint_angular_velocity(k) for k in range(1, i + 1)), Matrix([0, 0, 0]))

    def w_rel0(self, i: int) -> Matrix:
        """3x1 angular velocity of link ``i`` relative to link ``i-1``, world axes (0 if prismatic)."""
        self._link(i)
        self._warn_if_static("w_rel0")
        return self._joint_angular_velocity(i)

    def _joint_angular_velocity(self, k: int) -> Matrix:
        if self.joint_types[k - 1] == "p":
            return Matrix([0, 0, 0])
        return (self.q_dot(k) * self.joint_axis(k)).applyfunc(expand_mul)

    # ------------------------------------------------------------------ energies
    def link_kinetic_energy(self, i: int) -> Matrix:
        """1x1 kinetic energy of link ``i``: ``½ m vᵀv + ½ ωᵀ R I Rᵀ ω`` (= ``½ q̇ᵀ M_i q̇``)."""
        self._link(i)
        self._warn_if_static("link_kinetic_energy")
        terms = self._inertia_terms
        return Matrix([self._poly_to_sympy(terms.kinetic_energy(terms.link_terms[i - 1]))])

    def kinetic_energy(self) -> Matrix:
        """1x1 total kinetic energy ``½ q̇ᵀ M(q) q̇``."""
        self._warn_if_static("kinetic_energy")
        return Matrix([self._kinetic_energy()])

    def _kinetic_energy(self) -> Expr:
        terms = self._inertia_terms
        return self._cached("K", lambda: self._poly_to_sympy(terms.kinetic_energy(terms.inertia)))

    def link_potential_energy(self, i: int) -> Matrix:
        """1x1 potential energy of link ``i``: ``−m_i gᵀ r_cm(i)`` (``g`` the gravity acceleration)."""
        return Matrix([self._link_potential_energy(self._link(i))])

    def _link_potential_energy(self, i: int) -> Expr:
        return expand_mul(-self.m(i) * (self.gravity.T * self.r_cm(i))[0])

    def potential_energy(self) -> Matrix:
        """1x1 total potential energy, the sum over the links."""
        return Matrix([self._potential_energy()])

    def _potential_energy(self) -> Expr:
        return self._cached(
            "P",
            lambda: sum(
                (self._link_potential_energy(i) for i in range(1, self.dof + 1)), Rational(0)
            ),
        )

    def lagrangian(self) -> Expr:
        """Scalar Lagrangian ``L = K − P``."""
        self._warn_if_static("lagrangian")
        return self._kinetic_energy() - self._potential_energy()

    # ------------------------------------------------------------------ equations of motion
    def inertia_matrix(self, progress: bool = False) -> ImmutableMatrix:
        """nxn symmetric joint-space inertia matrix ``M(q) = Σ m_i Jv_iᵀ Jv_i + Jw_iᵀ R_i I_i R_iᵀ Jw_i``.

        ``progress=True`` shows a progress bar (on standard error) while it is derived.
        """
        if progress:
            return self._with_progress(True, "inertia matrix", self.inertia_matrix)
        terms = self._inertia_terms
        return self._cached(
            "M",
            lambda: ImmutableMatrix(
                [[self._poly_to_sympy(x) for x in row] for row in terms.inertia]
            ),
        )

    def christoffel_symbols(self, i: int, j: int, k: int, M=None) -> Expr:
        """``c_ijk = ½ (∂M_ij/∂q_k + ∂M_ik/∂q_j − ∂M_jk/∂q_i)`` (1-based), ``M`` by default the robot's."""
        i, j, k = (check_index(x, self.dof, "joint") for x in (i, j, k))
        M = self.inertia_matrix() if M is None else Matrix(M)
        if M.shape != (self.dof, self.dof):
            raise ValueError(f"M must be a {self.dof}x{self.dof} matrix, got shape {M.shape}")
        to_dummies, q = self._to_dummies(), self._symbols.q

        def partial(r, c, variable):
            return sum_of_products_derivative(M[r - 1, c - 1].xreplace(to_dummies), q[variable - 1])

        value = Rational(1, 2) * (partial(i, j, k) + partial(i, k, j) - partial(j, k, i))
        return value.xreplace(self._from_dummies())

    def coriolis_matrix(self, progress: bool = False) -> Matrix:
        """nxn Coriolis and centrifugal matrix ``C_ij = Σ_k c_ijk q̇_k`` (Christoffel symbols of ``M``).

        ``progress=True`` shows a progress bar (on standard error) while it is derived.
        """
        self._warn_if_static("coriolis_matrix")
        return Matrix(self._with_progress(progress, "Coriolis matrix", self._coriolis_matrix))

    def _coriolis_matrix(self) -> ImmutableMatrix:
        terms = self._inertia_terms
        return self._cached(
            "C",
            lambda: ImmutableMatrix(
                [
                    [self._poly_to_sympy(x) for x in row]
                    for row in terms.coriolis(self._progress_step)
                ]
            ),
        )

    def gravity_vector(self) -> Matrix:
        """nx1 gravity torques ``G = ∂P/∂q`` (``P`` the potential energy)."""
        return Matrix(self._gravity_vector())

    def _gravity_vector(self) -> ImmutableMatrix:
        def build():
            potential = self._potential_energy().xreplace(self._to_dummies())
            back = self._from_dummies()
            G = ImmutableMatrix(
                [sum_of_products_derivative(potential, q).xreplace(back) for q in self._symbols.q]
            )
            self._progress_step()
            return G

        return self._cached("G", build)

    def euler_lagrange_equations(self) -> list[Eq]:
        """The n equations ``Eq(d/dt ∂L/∂q̇_i − ∂L/∂q_i, tau_i)``, derived from :meth:`lagrangian`."""
        self._warn_if_static("euler_lagrange_equations")
        symbols, to_dummies, back = self._symbols, self._to_dummies(), self._from_dummies()
        L = expand_mul((self._kinetic_energy() - self._potential_energy()).xreplace(to_dummies))

        def d(expression, variable):
            return sum_of_products_derivative(expression, variable)

        equations = []
        for i, tau in enumerate(tau_symbols(self.dof)):
            momentum = expand_mul(d(L, symbols.qd[i]))
            rate_of_momentum = sum(
                d(momentum, symbols.q[k]) * symbols.qd[k]
                + d(momentum, symbols.qd[k]) * symbols.qdd[k]
                for k in range(self.dof)
            )
            left = expand_mul(rate_of_momentum - d(L, symbols.q[i]))
            equations.append(Eq(left.xreplace(back), tau))
        return equations

    def dynamic_model(self, progress: bool = False) -> Eq:
        """``Eq(M q̈ + C q̇ + G, τ)`` with an unevaluated ``MatAdd`` left side and ``[tau_1..tau_n]``.

        ``progress=True`` shows a progress bar (on standard error) while M, C and G are derived.
        """
        self._warn_if_static("dynamic_model")
        if progress:
            self._with_progress(
                True, "dynamic model", lambda: (self._coriolis_matrix(), self._gravity_vector())
            )
        rates = self._rates()
        qd = ImmutableMatrix(rates)
        qdd = ImmutableMatrix([rate.diff(t) for rate in rates])
        lhs = MatAdd(
            MatMul(self.inertia_matrix(), qdd),
            MatMul(self._coriolis_matrix(), qd),
            self._gravity_vector(),
        )
        return Eq(lhs, ImmutableMatrix(tau_symbols(self.dof)), evaluate=False)

    def dynamic_model_matrix_form(self) -> Eq:
        """Deprecated alias of :meth:`dynamic_model`."""
        warnings.warn(
            "dynamic_model_matrix_form() is deprecated; use dynamic_model()",
            DeprecationWarning,
            stacklevel=2,
        )
        return self.dynamic_model()

    # ------------------------------------------------------------------ recursive Newton-Euler route
    def _inverse_dynamics_program(self) -> InverseDynamicsExpression:
        def build():
            symbols = self._symbols
            used = set().union(
                *(x.free_symbols for x in [*self.masses, *self.gravity]),
                *(M.free_symbols for M in [*self.cm_positions, *self.inertia_tensors]),
                *(
                    row.a.free_symbols
                    | row.alpha.free_symbols
                    | row.d.free_symbols
                    | row.theta.free_symbols
                    for row in self.dh_rows
                ),
            )
            return inverse_dynamics_program(
                self.dh_rows,
                self.convention,
                symbols.q,
                symbols.qd,
                symbols.qdd,
                self.masses,
                self.cm_positions,
                self.inertia_tensors,
                Matrix(self.base[:3, :3]).T * self.gravity,
                numbered_symbols("x", exclude=used),
            )

        return self._cached("rnea", build)

    def inverse_dynamics_expression(self) -> InverseDynamicsExpression:
        """``τ(q, q̇, q̈)`` by a symbolic recursive Newton-Euler pass, as ``(subexpressions, tau)``.

        Like the output of ``sympy.cse``: ``subexpressions`` are ``(symbol, expression)`` pairs in
        evaluation order and ``tau`` the nx1 column of joint torques (forces for prismatic joints)
        in terms of them; ``.substituted()`` gives the full expressions. Equal to
        ``M q̈ + C q̇ + G``, but it takes seconds, not minutes, for a symbolic 6R.
        """
        self._warn_if_static("inverse_dynamics_expression")
        program, back = self._inverse_dynamics_program(), self._from_dummies()
        lines = tuple(
            (symbol, expression.xreplace(back)) for symbol, expression in program.subexpressions
        )
        return InverseDynamicsExpression(lines, program.tau.xreplace(back))

    def inverse_dynamics_function(self, parameters=None) -> Callable:
        """NumPy function ``tau(q, qd, qdd)`` (arrays ``(n,)`` or ``(N, n)``) from the symbolic RNEA.

        ``parameters`` maps the remaining symbols (lengths, masses, ``g``, ...) to numbers; symbols
        left without a value raise ``ValueError`` ("no numerical value") naming them. Cached per
        parameter set until a dynamic parameter changes.
        """
        from moro._model.parameters import checked_parameters, missing_values_error

        values = checked_parameters(parameters)

        def build():
            program, symbols = self._inverse_dynamics_program(), self._symbols
            lines = tuple((s, e.xreplace(values)) for s, e in program.subexpressions)
            tau = program.tau.xreplace(values)
            known = {*symbols.q, *symbols.qd, *symbols.qdd, *(s for s, _ in lines)}
            missing = set().union(tau.free_symbols, *(e.free_symbols for _, e in lines)) - known
            if missing:
                raise missing_values_error(missing)
            expression = InverseDynamicsExpression(lines, tau)
            return numpy_function(expression, symbols.q, symbols.qd, symbols.qdd)

        return self._cached(("tau_function", frozenset(values.items())), build)
