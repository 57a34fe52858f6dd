"""Symbolic dynamics of a serial robot: CoM kinematics, energies, ``M``, ``C``, ``G``, equations.

:class:`SymbolicDynamics` is owned by :class:`moro.core.Robot`, which delegates to it and drops it
when a dynamic parameter changes. Conventions: the centre of mass of link ``i`` is given in frame
{i}, its inertia tensor about the centre of mass with axes of {i}, gravity as the acceleration
vector in frame {0}; vectors and Jacobians are expressed in the world frame, which is frame {0}
unless the robot has a ``base`` (then, like ``robot.numeric()``, gravity is taken in world axes).
The model is ``τ = M(q) q̈ + C(q, q̇) q̇ + G(q) + F(q̇)``: ``M`` includes each joint's armature
``Ia_i`` on its diagonal (so the kinetic energy has ``½ Ia_i q̇_i²``), ``F_i = Fv_i q̇_i + Fc_i
sign(q̇_i)`` is the joint friction (``sign(0) = 0``); ``C`` and ``G`` are rigid-body terms.

``M`` and ``C`` are built in canonical product-to-sum trigonometric form (``cos(2*q2 + q3)``
rather than products of cosines, see :mod:`moro._symbolic.trig_polynomial`), which is reduced by
construction: no ``sin² + cos²`` pairs remain and no ``simplify`` runs. Potential energies and
``G`` keep the product form of the forward kinematics, which is already reduced. Exact input stays
exact, floats stay floats. Indices are taken as valid (the facade checks them).
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from typing import Any

from sympy import (
    Eq,
    Expr,
    ImmutableMatrix,
    MatAdd,
    MatMul,
    Matrix,
    Rational,
    Symbol,
    diag,
    expand_mul,
    numbered_symbols,
    sign,
)

from moro._display.progress import ProgressBar
from moro._model.dynamic_parameters import JOINT_COEFFICIENTS, DynamicParameters
from moro._symbolic.canonical_sympy import garbage_collection_paused
from moro._symbolic.kinematics import sum_of_products_derivative
from moro._symbolic.lagrangian import InertiaTerms, JointSymbols, joint_symbols
from moro._symbolic.regressor import (
    DynamicRegressorExpression,
    joint_columns,
    link_parameters,
    rigid_body_regressor,
)
from moro._symbolic.rnea import InverseDynamicsExpression, inverse_dynamics_program, numpy_function
from moro._symbolic.robot_kinematics import RobotKinematics
from moro._symbolic.subexpression_forms import (
    RigidBodyModel,
    SubexpressionForm,
    coriolis_form,
    gravity_form,
    inertia_form,
)
from moro.abc import t
from moro.errors import InvalidValueError

WARNING_STACK_LEVEL = 4  # warnings point at the caller of the Robot method that delegated here


def tau_symbols(n: int) -> list[Symbol]:
    """Joint torque/force symbols ``tau_1 .. tau_n`` (real; equal to ``moro.abc.tau<i>``)."""
    return [Symbol(f"tau_{i}", real=True) for i in range(1, n + 1)]


class SymbolicDynamics:
    """The symbolic dynamics of one robot under one set of dynamic parameters.

    Parameters
    ----------
    kinematics : RobotKinematics
        The robot's rows, convention, base and its frame poses and Jacobians.
    parameters : DynamicParameters
        Masses, centres of mass, inertia tensors and gravity, read when a result needs them
        (an unset one raises its "not defined" error then).
    label : str
        The robot's name for progress bars (``"Robot RR"``).

    Every result is computed once and kept: the owner builds a new object when a parameter
    changes.
    """

    def __init__(
        self, kinematics: RobotKinematics, parameters: DynamicParameters, label: str
    ) -> None:
        self._kinematics = kinematics
        self._parameters = parameters
        self._label = label
        self._results: dict = {}
        self._progress_bar: ProgressBar | None = None
        rows = kinematics.rows
        self._rows = rows
        self._dof = len(rows)
        self._qs = [row.variable for row in rows]
        self._rates = [q.diff(t) for q in self._qs]

    # ------------------------------------------------------------------ internals
    def _cached(self, name: Any, build: Callable):
        if name not in self._results:
            self._results[name] = build()
        return self._results[name]

    @property
    def _symbols(self) -> JointSymbols:
        return self._cached(
            "symbols",
            lambda: joint_symbols(
                self._rows, self._qs, self._rates, [rate.diff(t) for rate in self._rates]
            ),
        )

    def _to_dummies(self) -> dict:
        """``q_i(t)``, ``q̇_i`` -> the plain dummies used for differentiation."""
        symbols, mapping = self._symbols, {}
        for k, (q, rate) in enumerate(zip(self._qs, self._rates)):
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

    def _poly_matrix(self, build: Callable[[], list[list]]) -> ImmutableMatrix:
        """The matrix of polynomials ``build()`` in SymPy, each distinct polynomial object
        converted once (both halves of a symmetric ``M`` are the same objects); the cyclic garbage
        collector is paused throughout (10^6 objects are made, none of them garbage)."""
        with garbage_collection_paused():
            rows = build()
            distinct = list({id(x): x for row in rows for x in row}.values())
            converted = dict(zip(map(id, distinct), self._symbols.algebra.to_sympy_many(distinct)))
            return ImmutableMatrix([[converted[id(x)] for x in row] for row in rows])

    def _reduced(self, expression: Expr) -> Expr:
        """``expression`` (polynomial in cos/sin of the joint angles) in canonical reduced form."""
        algebra = self._symbols.algebra
        return self._poly_to_sympy(algebra.convert(expression.xreplace(self._to_dummies())))

    def warn_if_static(self, method: str) -> None:
        """Warn that the rates of joint variables that are not functions of ``t`` are taken as 0."""
        static = [str(q) for q, rate in zip(self._qs, self._rates) if rate == 0]
        if static:
            warnings.warn(
                f"{method}: the joint variables {', '.join(static)} are not time-dependent (not "
                "functions of t), so their rates are taken as 0; use time-dependent joint "
                "variables such as moro.abc.q1 or sympy.physics.vector.dynamicsymbols",
                UserWarning,
                stacklevel=WARNING_STACK_LEVEL,
            )

    @property
    def _inertia_terms(self) -> InertiaTerms:
        parameters = self._parameters
        return self._cached(
            "inertia_terms",
            lambda: InertiaTerms(
                self._rows,
                self._kinematics.convention,
                self._symbols,
                parameters.masses,
                parameters.cm_positions,
                parameters.inertia_tensors,
                on_link=self._progress_step,
            ),
        )

    def _progress_step(self) -> None:
        """One step of the progress bar of the running derivation, if one was asked for."""
        if self._progress_bar is not None:
            self._progress_bar.update()

    def _with_progress(self, progress: bool, label: str, build: Callable):
        """Run ``build()`` under a progress bar of ``2 dof + 1`` steps (M by link, C by row, G)."""
        with ProgressBar(2 * self._dof + 1, f"{label} of {self._label}", progress) as bar:
            self._progress_bar = bar
            try:
                return build()
            finally:
                self._progress_bar = None

    def _with_armature(self, M: ImmutableMatrix) -> ImmutableMatrix:
        """The rigid-body ``M`` plus ``diag(Ia_1 .. Ia_n)``."""
        return ImmutableMatrix(M + diag(*self._parameters.joint_coefficients("armature")))

    def _friction(self, qd: list) -> list[Expr]:
        """Per joint ``Fv_i qd_i + Fc_i sign(qd_i)`` for the rates ``qd``."""
        viscous = self._parameters.joint_coefficients("viscous_friction")
        coulomb = self._parameters.joint_coefficients("coulomb_friction")
        return [b * v + c * sign(v) for b, c, v in zip(viscous, coulomb, qd)]

    # ------------------------------------------------------------------ link CoM kinematics
    def I_cm0(self, i: int) -> Matrix:
        """3x3 inertia tensor of link ``i`` about its centre of mass in world axes, ``R I Rᵀ``."""
        R = Matrix(self._kinematics.frame_pose(i)[:3, :3])
        inertia = self._parameters.inertia_tensors[i - 1]
        return (R * inertia * R.T).applyfunc(self._reduced)

    def r_cm(self, i: int) -> Matrix:
        """3x1 position of the centre of mass of link ``i`` in the world frame."""
        cm = self._parameters.cm_positions[i - 1]
        pose = Matrix(self._kinematics.frame_pose(i))
        return (pose[:3, 3] + pose[:3, :3] * cm).applyfunc(expand_mul)

    def J_cm_i(self, i: int) -> Matrix:
        """6xn geometric Jacobian of the centre of mass of link ``i`` (rows ``[v; w]``, world)."""
        cm = self._parameters.cm_positions[i - 1]
        jacobian = self._cached(
            ("J_cm", i),
            lambda: ImmutableMatrix(self._kinematics.link_point_jacobian(cm, i)),
        )
        return Matrix(jacobian)

    def v_cm(self, i: int) -> Matrix:
        """3x1 velocity ``d r_cm(i)/dt`` of the centre of mass of link ``i``, world axes."""
        self.warn_if_static("v_cm")
        return (self.J_cm_i(i)[:3, :] * Matrix(self._rates)).applyfunc(expand_mul)

    def w(self, i: int) -> Matrix:
        """3x1 angular velocity of link ``i``, world axes: ``Σ q̇_k z_k``, revolute ``k <= i``."""
        self.warn_if_static("w")
        return sum((self._joint_angular_velocity(k) for k in range(1, i + 1)), Matrix([0, 0, 0]))

    def w_rel0(self, i: int) -> Matrix:
        """3x1 angular velocity of link ``i`` relative to link ``i-1``, world (0: prismatic)."""
        self.warn_if_static("w_rel0")
        return self._joint_angular_velocity(i)

    def _joint_angular_velocity(self, k: int) -> Matrix:
        if self._rows[k - 1].joint_type == "p":
            return Matrix([0, 0, 0])
        return (self._rates[k - 1] * self._kinematics.joint_axis(k)).applyfunc(expand_mul)

    # ------------------------------------------------------------------ energies
    def link_kinetic_energy(self, i: int) -> Matrix:
        """1x1 kinetic energy of link ``i``: ``½ m vᵀv + ½ ωᵀ R I Rᵀ ω`` (= ``½ q̇ᵀ M_i q̇``)."""
        self.warn_if_static("link_kinetic_energy")
        terms = self._inertia_terms
        return Matrix([self._poly_to_sympy(terms.kinetic_energy(terms.link_terms[i - 1]))])

    def kinetic_energy(self) -> Matrix:
        """1x1 total kinetic energy ``½ q̇ᵀ M(q) q̇``."""
        self.warn_if_static("kinetic_energy")
        return Matrix([self._kinetic_energy()])

    def _kinetic_energy(self) -> Expr:
        terms = self._inertia_terms
        armature = self._parameters.joint_coefficients("armature")
        rotors = sum(
            (Rational(1, 2) * a * v**2 for a, v in zip(armature, self._rates)), Rational(0)
        )
        return self._cached(
            "K", lambda: self._poly_to_sympy(terms.kinetic_energy(terms.inertia)) + rotors
        )

    def link_potential_energy(self, i: int) -> Matrix:
        """1x1 potential energy of link ``i``: ``−m_i gᵀ r_cm(i)`` (``g`` the gravity)."""
        return Matrix([self._link_potential_energy(i)])

    def _link_potential_energy(self, i: int) -> Expr:
        mass = self._parameters.masses[i - 1]
        return expand_mul(-mass * (self._parameters.gravity.T * self.r_cm(i))[0])

    def potential_energy(self) -> Matrix:
        """1x1 total potential energy, the sum over the links."""
        return Matrix([self._potential_energy()])

    def _potential_energy(self) -> Expr:
        return self._cached(
            "P",
            lambda: sum(
                (self._link_potential_energy(i) for i in range(1, self._dof + 1)), Rational(0)
            ),
        )

    def lagrangian(self) -> Expr:
        """Scalar Lagrangian ``L = K − P``."""
        self.warn_if_static("lagrangian")
        return self._kinetic_energy() - self._potential_energy()

    # ------------------------------------------------------------------ equations of motion
    def inertia_matrix(self, progress: bool = False) -> ImmutableMatrix:
        """nxn symmetric joint-space inertia matrix ``M(q)``, optionally under a progress bar."""
        if progress:
            return self._with_progress(True, "inertia matrix", self.inertia_matrix)
        return self._cached(
            "M", lambda: self._with_armature(self._poly_matrix(lambda: self._inertia_terms.inertia))
        )

    def christoffel_symbols(self, i: int, j: int, k: int, M: Any = None) -> Expr:
        """``c_ijk = ½ (∂M_ij/∂q_k + ∂M_ik/∂q_j − ∂M_jk/∂q_i)`` (1-based), ``M`` by default ours."""
        M = self.inertia_matrix() if M is None else Matrix(M)
        if M.shape != (self._dof, self._dof):
            expected = f"a {self._dof}x{self._dof} matrix"
            raise InvalidValueError(
                "M", M.shape, expected, f"M must be {expected}, got shape {M.shape}"
            )
        to_dummies, q = self._to_dummies(), self._symbols.q

        def partial(r, c, variable):
            return sum_of_products_derivative(M[r - 1, c - 1].xreplace(to_dummies), q[variable - 1])

        value = Rational(1, 2) * (partial(i, j, k) + partial(i, k, j) - partial(j, k, i))
        return value.xreplace(self._from_dummies())

    def coriolis_matrix(self, progress: bool = False) -> Matrix:
        """nxn Coriolis and centrifugal matrix ``C_ij = Σ_k c_ijk q̇_k``."""
        self.warn_if_static("coriolis_matrix")
        return Matrix(self._with_progress(progress, "Coriolis matrix", self._coriolis_matrix))

    def _coriolis_matrix(self) -> ImmutableMatrix:
        return self._cached(
            "C",
            lambda: self._poly_matrix(lambda: self._inertia_terms.coriolis(self._progress_step)),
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
        """The n equations ``Eq(d/dt ∂L/∂q̇_i − ∂L/∂q_i, tau_i)``, from :meth:`lagrangian`."""
        self.warn_if_static("euler_lagrange_equations")
        symbols, to_dummies, back = self._symbols, self._to_dummies(), self._from_dummies()
        L = expand_mul((self._kinetic_energy() - self._potential_energy()).xreplace(to_dummies))

        def d(expression, variable):
            return sum_of_products_derivative(expression, variable)

        equations, friction = [], self._friction(self._rates)
        for i, tau in enumerate(tau_symbols(self._dof)):
            momentum = expand_mul(d(L, symbols.qd[i]))
            rate_of_momentum = sum(
                d(momentum, symbols.q[k]) * symbols.qd[k]
                + d(momentum, symbols.qd[k]) * symbols.qdd[k]
                for k in range(self._dof)
            )
            left = expand_mul(rate_of_momentum - d(L, symbols.q[i]))
            equations.append(Eq(left.xreplace(back) + friction[i], tau))
        return equations

    def dynamic_model(self, progress: bool = False) -> Eq:
        """``Eq(M q̈ + C q̇ + G, τ)``, an unevaluated ``MatAdd`` left side and ``[tau_1..tau_n]``."""
        self.warn_if_static("dynamic_model")
        if progress:
            self._with_progress(
                True, "dynamic model", lambda: (self._coriolis_matrix(), self._gravity_vector())
            )
        qd = ImmutableMatrix(self._rates)
        qdd = ImmutableMatrix([rate.diff(t) for rate in self._rates])
        terms = [
            MatMul(self.inertia_matrix(), qdd),
            MatMul(self._coriolis_matrix(), qd),
            self._gravity_vector(),
        ]
        friction = ImmutableMatrix(self._friction(self._rates))
        if not friction.is_zero_matrix:
            terms.append(friction)
        lhs = MatAdd(*terms)
        return Eq(lhs, ImmutableMatrix(tau_symbols(self._dof)), evaluate=False)

    # ------------------------------------------------------------------ recursive Newton-Euler
    def _inverse_dynamics_program(self) -> InverseDynamicsExpression:
        def build():
            symbols, parameters = self._symbols, self._parameters
            masses, gravity = parameters.masses, parameters.gravity
            cm_positions, inertias = parameters.cm_positions, parameters.inertia_tensors
            joint_terms = [
                a * acceleration + f
                for a, acceleration, f in zip(
                    parameters.joint_coefficients("armature"),
                    symbols.qdd,
                    self._friction(symbols.qd),
                )
            ]
            used = set().union(
                *(x.free_symbols for x in [*masses, *gravity, *joint_terms]),
                *(M.free_symbols for M in [*cm_positions, *inertias]),
                *(entry.free_symbols for row in self._rows for entry in row.entries),
            )
            program = inverse_dynamics_program(
                self._rows,
                self._kinematics.convention,
                symbols.q,
                symbols.qd,
                symbols.qdd,
                masses,
                cm_positions,
                inertias,
                Matrix(self._kinematics.base[:3, :3]).T * gravity,
                numbered_symbols("x", exclude=used),
            )
            tau = program.tau + ImmutableMatrix(joint_terms)
            return InverseDynamicsExpression(program.subexpressions, ImmutableMatrix(tau))

        return self._cached("rnea", build)

    def inverse_dynamics_expression(self) -> InverseDynamicsExpression:
        """``τ(q, q̇, q̈)`` by a symbolic recursive Newton-Euler pass, ``(subexpressions, tau)``."""
        self.warn_if_static("inverse_dynamics_expression")
        program, back = self._inverse_dynamics_program(), self._from_dummies()
        lines = tuple(
            (symbol, expression.xreplace(back)) for symbol, expression in program.subexpressions
        )
        return InverseDynamicsExpression(lines, program.tau.xreplace(back))

    # ------------------------------------------------------------------ subexpression forms
    def _base_gravity(self) -> Matrix:
        """Gravity (given in world axes) in the axes of frame {0}."""
        return Matrix(self._kinematics.base[:3, :3]).T * self._parameters.gravity

    def subexpression_form(self, kind: str) -> SubexpressionForm:
        """``M`` (with armature), ``C`` or ``G`` (``kind`` ``"M"``, ``"C"``, ``"G"``) as
        ``(replacements, matrix)``, from Newton-Euler passes (see ``subexpression_forms``)."""
        if kind == "C":
            self.warn_if_static("coriolis_matrix")

        def build():
            symbols, parameters = self._symbols, self._parameters
            model = RigidBodyModel(
                self._rows,
                self._kinematics.convention,
                symbols.q,
                symbols.qd,
                parameters.masses,
                parameters.cm_positions,
                parameters.inertia_tensors,
                self._base_gravity() if kind == "G" else None,
            )
            armature = parameters.joint_coefficients("armature")
            used = set().union(
                *(x.free_symbols for x in [*model.masses, *armature]),
                *(x.free_symbols for x in [*model.cm_positions, *model.inertias]),
                *(entry.free_symbols for row in self._rows for entry in row.entries),
            )
            build_form = {"M": inertia_form, "C": coriolis_form, "G": gravity_form}[kind]
            form = build_form(model, numbered_symbols("x", exclude=used))
            back = self._from_dummies()
            lines = tuple((s, e.xreplace(back)) for s, e in form.replacements)
            matrix = form.matrix.xreplace(back)
            return SubexpressionForm(lines, self._with_armature(matrix) if kind == "M" else matrix)

        return self._cached(("form", kind), build)

    def inverse_dynamics_function(self, values: dict) -> Callable:
        """NumPy ``tau(q, qd, qdd)`` from the symbolic RNEA with the checked ``values`` mapping.

        Symbols left without a value raise the "no numerical value" error naming them.
        """

        def build():
            program, symbols = self._inverse_dynamics_program(), self._symbols
            expression = InverseDynamicsExpression(
                *self._numeric_program(program.subexpressions, program.tau, values)
            )
            return numpy_function(expression, symbols.q, symbols.qd, symbols.qdd)

        return self._cached(("tau_function", frozenset(values.items())), build)

    def _numeric_program(self, subexpressions, matrix, values: dict) -> tuple:
        """``(lines, matrix)`` of a program under ``values``; symbols other than the joint
        dummies left without a value raise the "no numerical value" error naming them."""
        from moro._model.parameters import missing_values_error

        symbols = self._symbols
        lines = tuple((s, e.xreplace(values)) for s, e in subexpressions)
        matrix = matrix.xreplace(values)
        known = {*symbols.q, *symbols.qd, *symbols.qdd, *(s for s, _ in lines)}
        missing = set().union(matrix.free_symbols, *(e.free_symbols for _, e in lines)) - known
        if missing:
            raise missing_values_error(missing)
        return lines, matrix

    # ------------------------------------------------------------------ dynamic regressor
    def _regressor_program(self) -> DynamicRegressorExpression:
        def build():
            symbols = self._symbols
            gravity = Matrix(self._kinematics.base[:3, :3]).T * self._parameters.gravity
            used = set().union(
                gravity.free_symbols, *(e.free_symbols for row in self._rows for e in row.entries)
            )
            rigid = rigid_body_regressor(
                self._rows,
                self._kinematics.convention,
                (symbols.q, symbols.qd, symbols.qdd),
                gravity,
                numbered_symbols("y", exclude=used),
            )
            Y = rigid.Y.row_join(joint_columns(symbols.qd, symbols.qdd))
            return DynamicRegressorExpression(rigid.subexpressions, ImmutableMatrix(Y))

        return self._cached("regressor", build)

    def dynamic_regressor(self) -> DynamicRegressorExpression:
        """``n x 13 n`` regressor ``Y(q, q̇, q̈)`` with ``τ = Y π`` as ``(subexpressions, Y)``
        (layout in :mod:`moro._symbolic.regressor`), in the robot's joint variables."""
        self.warn_if_static("dynamic_regressor")
        program, back = self._regressor_program(), self._from_dummies()
        lines = tuple((s, e.xreplace(back)) for s, e in program.subexpressions)
        return DynamicRegressorExpression(lines, program.Y.xreplace(back))

    def dynamic_regressor_function(self, values: dict) -> Callable:
        """NumPy ``Y(q, qd, qdd)``, ``(n, 13 n)`` or ``(N, n, 13 n)``, under ``values``."""

        def build():
            program, symbols = self._regressor_program(), self._symbols
            lines, Y = self._numeric_program(program.subexpressions, program.Y, values)
            flat = InverseDynamicsExpression(lines, ImmutableMatrix(list(Y)))
            entries = numpy_function(flat, symbols.q, symbols.qd, symbols.qdd)
            shape = Y.shape

            def regressor(q, qd, qdd):
                values = entries(q, qd, qdd)
                return values.reshape(*values.shape[:-1], *shape)

            regressor.__doc__ = f"Dynamic regressor Y(q, qd, qdd) {shape}; arrays (n,) or (N, n)."
            return regressor

        return self._cached(("regressor_function", frozenset(values.items())), build)

    def dynamic_parameters_vector(self) -> ImmutableMatrix:
        """``13 n x 1`` standard parameters ``π`` of the robot, in the regressor's layout."""
        parameters = self._parameters
        links = zip(parameters.masses, parameters.cm_positions, parameters.inertia_tensors)
        coefficients = zip(*(parameters.joint_coefficients(name) for name in JOINT_COEFFICIENTS))
        values = [x for link in links for x in link_parameters(*link)]
        values += [x for triple in coefficients for x in triple]
        return ImmutableMatrix([expand_mul(x) for x in values])
