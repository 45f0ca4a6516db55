"""L-systems: grammar text → integer arrays → derived strings → turtle geometry.

Three stages, as L-Py separates them (STYLE.md 7): :func:`derive_many` rewrites (Numba,
:mod:`fractscape.kernels.lsystem`), :func:`interpret_many` walks the strings with a 3D
turtle (:mod:`fractscape.kernels.turtle`), and the caller turns the segments into meshes
or polylines.

Grammar text follows "The Algorithmic Beauty of Plants" (ABOP, Prusinkiewicz &
Lindenmayer 1990): modules are one character with optional parameters, ``F(l*r, w)``;
productions read ``pred : condition -> successor`` (condition optional), and a stochastic
production carries its weight in the arrow, ``F -(0.33)-> F[+F]F``. Productions are tried in
the order written: the first matching deterministic one applies (so a specific condition
listed before a general one wins), or a draw by weight among the matching stochastic ones. Expressions use the
predecessor's formal parameters, the grammar's constants, numbers, ``+ - * / **``,
comparisons, ``and or not``, ``sqrt sin cos abs floor exp log min max`` and ``rand()``,
a uniform deviate on [−1, 1) (ξ of the paper's eq. (8)), keyed by plant, iteration,
position and draw so that derivations do not depend on threads.

Examples (the thesis's systems, 2.2 and 4.1, as ABOP writes them)::

    >>> koch = LSystem("F", ["F -> F+F--F+F"])
    >>> koch.derive(2).text()
    'F+F--F+F+F+F--F+F--F+F--F+F+F+F--F+F'
"""

from __future__ import annotations

import ast
import math
import re
from array import array
from dataclasses import dataclass, field

import numpy as np

from ..errors import FractscapeError

__all__ = ["MAX_PARAMS", "STACK", "N_SYMBOLS", "DEFAULT_MAX_SYMBOLS", "TURTLE_ACTIONS", "ACTION_NAMES",
           "LSystemError", "Production", "parse_production", "LSystem", "Strings", "Grammars", "pack",
           "derive_many", "Geometry", "UPRIGHT", "PLANAR", "interpret_many"]

MAX_PARAMS = 4            # kernels.lsystem.MAX_PARAMS (kept here so parsing needs no Numba)
STACK = 32
N_SYMBOLS = 128
DEFAULT_MAX_SYMBOLS = 50_000_000

#: ABOP's turtle symbols and what they do (kernels.turtle's A_* codes)
TURTLE_ACTIONS = {"F": 1, "f": 2, "+": 3, "-": 4, "&": 5, "^": 6, "\\": 7, "/": 8, "|": 9,
                  "[": 10, "]": 11, "!": 12, "L": 13, "$": 14}
ACTION_NAMES = {"draw": 1, "move": 2, "yaw_left": 3, "yaw_right": 4, "pitch_down": 5, "pitch_up": 6,
                "roll_left": 7, "roll_right": 8, "turn_around": 9, "push": 10, "pop": 11, "width": 12,
                "leaf": 13, "vertical": 14}
_TYPOGRAPHIC = str.maketrans({"−": "-", "–": "-", "∧": "^", "→": "->", " ": " "})
_FUNCTIONS = {"sqrt": 18, "sin": 19, "cos": 20, "abs": 21, "floor": 22, "exp": 23, "log": 24}
_BINARY = {ast.Add: 2, ast.Sub: 3, ast.Mult: 4, ast.Div: 5, ast.Pow: 6}
_COMPARE = {ast.Lt: 9, ast.LtE: 10, ast.Gt: 11, ast.GtE: 12, ast.Eq: 13, ast.NotEq: 14}
OP_CONST, OP_PARAM, OP_NEG, OP_NOT, OP_AND, OP_OR, OP_RAND, OP_MIN, OP_MAX = 0, 1, 7, 8, 15, 16, 17, 25, 26


class LSystemError(FractscapeError, ValueError):
    """A grammar that cannot be parsed, or a derivation that outgrows its cap."""

    exit_code = 2


# --- parsing -------------------------------------------------------------------------------

def _split_modules(text: str, where: str) -> list[tuple[str, list[str]]]:
    """'F(l*r,2)+X' → [('F', ['l*r', '2']), ('+', []), ('X', [])]."""
    out = []
    i = 0
    text = text.translate(_TYPOGRAPHIC)
    while i < len(text):
        ch = text[i]
        if ch.isspace():
            i += 1
            continue
        if ch in "()," or ord(ch) >= N_SYMBOLS or not ch.isprintable():
            raise LSystemError(f"{where}: unexpected {ch!r} at character {i + 1}; a module is one ASCII "
                               "character with optional (parameters)")
        i += 1
        args: list[str] = []
        if i < len(text) and text[i] == "(":
            depth, start, i = 1, i + 1, i + 1
            current = start
            while i < len(text) and depth:
                if text[i] == "(":
                    depth += 1
                elif text[i] == ")":
                    depth -= 1
                elif text[i] == "," and depth == 1:
                    args.append(text[current:i])
                    current = i + 1
                i += 1
            if depth:
                raise LSystemError(f"{where}: unclosed '(' after {ch!r}")
            args.append(text[current:i - 1])
            if any(not a.strip() for a in args):
                raise LSystemError(f"{where}: empty parameter in {ch}({text[start:i - 1]})")
            if len(args) > MAX_PARAMS:
                raise LSystemError(f"{where}: {ch!r} has {len(args)} parameters; at most {MAX_PARAMS}")
        out.append((ch, args))
    return out


class _Compiler:
    """Compiles an expression to reverse Polish (opcode, argument) pairs."""

    def __init__(self, formals: list[str], constants: dict[str, float], where: str):
        self.formals = formals
        self.constants = constants
        self.where = where
        self.code: list[tuple[int, float]] = []
        self.depth = 0
        self.deepest = 0

    def _push(self, op: int, value: float = 0.0) -> None:
        self.code.append((op, float(value)))
        self.depth += 1
        self.deepest = max(self.deepest, self.depth)

    def _op(self, op: int, pops: int) -> None:
        self.code.append((op, 0.0))
        self.depth -= pops - 1

    def compile(self, text: str) -> list[tuple[int, float]]:
        source = text.translate(_TYPOGRAPHIC).strip()
        try:
            tree = ast.parse(source, mode="eval")
        except SyntaxError:
            raise LSystemError(f"{self.where}: cannot read the expression {source!r}") from None
        self._node(tree.body, source)
        if self.deepest > STACK:
            raise LSystemError(f"{self.where}: expression {source!r} nests deeper than {STACK}")
        return self.code

    def _node(self, node, source: str) -> None:
        if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)) and not isinstance(node.value, bool):
            self._push(OP_CONST, node.value)
        elif isinstance(node, ast.Name):
            if node.id in self.formals:
                self._push(OP_PARAM, self.formals.index(node.id))
            elif node.id in self.constants:
                self._push(OP_CONST, self.constants[node.id])
            elif node.id == "pi":
                self._push(OP_CONST, math.pi)
            else:
                known = ", ".join(self.formals + sorted(self.constants)) or "none"
                raise LSystemError(f"{self.where}: unknown name {node.id!r} in {source!r} "
                                   f"(parameters and constants: {known})")
        elif isinstance(node, ast.BinOp) and type(node.op) in _BINARY:
            self._node(node.left, source)
            self._node(node.right, source)
            self._op(_BINARY[type(node.op)], 2)
        elif isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd, ast.Not)):
            self._node(node.operand, source)
            if isinstance(node.op, ast.USub):
                self._op(OP_NEG, 1)
            elif isinstance(node.op, ast.Not):
                self._op(OP_NOT, 1)
        elif isinstance(node, ast.Compare) and all(type(o) in _COMPARE for o in node.ops):
            # a < b < c is (a < b) and (b < c)
            left = node.left
            for i, (op, right) in enumerate(zip(node.ops, node.comparators)):
                self._node(left, source)
                self._node(right, source)
                self._op(_COMPARE[type(op)], 2)
                if i:
                    self._op(OP_AND, 2)
                left = right
        elif isinstance(node, ast.BoolOp):
            self._node(node.values[0], source)
            for value in node.values[1:]:
                self._node(value, source)
                self._op(OP_AND if isinstance(node.op, ast.And) else OP_OR, 2)
        elif isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and not node.keywords:
            name, args = node.func.id, node.args
            if name == "rand" and not args:
                self._push(OP_RAND)
            elif name in _FUNCTIONS and len(args) == 1:
                self._node(args[0], source)
                self._op(_FUNCTIONS[name], 1)
            elif name in ("min", "max") and len(args) >= 2:
                self._node(args[0], source)
                for a in args[1:]:
                    self._node(a, source)
                    self._op(OP_MIN if name == "min" else OP_MAX, 2)
            else:
                raise LSystemError(f"{self.where}: unknown function {name}() with {len(args)} "
                                   f"argument(s) in {source!r}")
        else:
            raise LSystemError(f"{self.where}: {source!r} is not an arithmetic expression "
                               "(numbers, parameters, + - * / **, comparisons, and/or/not, functions)")


@dataclass(frozen=True)
class Production:
    predecessor: str
    formals: tuple[str, ...]
    condition: list                 # RPN code, empty = true
    weight: float                   # 0: deterministic; > 0: stochastic, written -(w)->
    successor: list                 # [(symbol, [code per parameter])]
    text: str


def parse_production(text: str, constants: dict[str, float], where: str = "production") -> Production:
    """``pred(a, b) : cond -> successor`` or ``pred -(w)-> successor`` (ABOP's notation), parsed.

    Parameters
    ----------
    text : str
        The production; either form may carry a ``: condition`` (empty or ``*``: always). The
        typographic −, –, ∧ and → read as ``-``, ``-``, ``^`` and ``->``.
    constants : dict of str → float
        Names usable in the expressions besides the predecessor's formal parameters.
    where : str, optional
        Prefix of the error messages (the system and production).

    Returns
    -------
    Production
        The predecessor symbol and its formal parameters, the condition as reverse Polish code
        (empty: always true), the weight (0: deterministic; > 0: stochastic, written -(w)->), the
        successor as [(symbol, [code per parameter])] and ``text``.

    Raises
    ------
    LSystemError
        If there is no arrow; the weight is not a positive, finite number (parameters and
        ``rand()`` are not allowed in it); the predecessor is not one module, or its formal
        parameters are not distinct names; or a module or expression cannot be read.
    """
    src = text.translate(_TYPOGRAPHIC)
    weight = 0.0                        # deterministic
    arrow = re.search(r"-\(([^()]*)\)->", src)
    if arrow and (src.find("->") < 0 or arrow.start() < src.find("->")):
        head, w_text, successor = src[:arrow.start()], arrow.group(1), src[arrow.end():]
        try:
            code = _Compiler([], constants, where).compile(w_text)
            if any(op in (OP_PARAM, OP_RAND) for op, _ in code):
                raise LSystemError(where)
            weight = _evaluate_python(code)
        except (LSystemError, ArithmeticError, ValueError):
            raise LSystemError(f"{where}: the weight in -({w_text})-> must be a number") from None
        if not weight > 0 or not math.isfinite(weight):
            raise LSystemError(f"{where}: the weight in -({w_text})-> must be positive")
    elif "->" in src:
        head, successor = src.split("->", 1)
    else:
        raise LSystemError(f"{where}: expected 'predecessor -> successor', got {text!r}")
    condition_text = None
    if ":" in head:
        head, condition_text = head.split(":", 1)
    pred = _split_modules(head, where)
    if len(pred) != 1:
        raise LSystemError(f"{where}: the predecessor must be one module, got {head.strip()!r}")
    symbol, formals = pred[0][0], [f.strip() for f in pred[0][1]]
    for f in formals:
        if not f.isidentifier():
            raise LSystemError(f"{where}: formal parameter {f!r} of {symbol!r} must be a name")
    if len(set(formals)) != len(formals):
        raise LSystemError(f"{where}: repeated formal parameter in {symbol}({', '.join(formals)})")
    condition = []
    if condition_text is not None and condition_text.strip() not in ("", "*"):
        condition = _Compiler(formals, constants, where).compile(condition_text)
    modules = [(s, [_Compiler(formals, constants, where).compile(a) for a in args])
               for s, args in _split_modules(successor, where)]
    return Production(symbol, tuple(formals), condition, weight, modules, text)


def _constant_module(symbol: str, args: list[str], constants: dict, where: str):
    values = []
    for a in args:
        code = _Compiler([], constants, where).compile(a)
        if any(op in (OP_PARAM, OP_RAND) for op, _ in code):
            raise LSystemError(f"{where}: axiom parameters must be constants, got {a!r}")
        try:
            values.append(_evaluate_python(code))
        except (ArithmeticError, ValueError):
            raise LSystemError(f"{where}: cannot evaluate the axiom parameter {a!r}") from None
    return symbol, values


def _evaluate_python(code) -> float:
    """Evaluate constant RPN code (axiom parameters) in Python."""
    import operator as o

    binary = {2: o.add, 3: o.sub, 4: o.mul, 5: o.truediv, 6: o.pow, 9: o.lt, 10: o.le, 11: o.gt, 12: o.ge,
              13: o.eq, 14: o.ne, 15: lambda a, b: bool(a) and bool(b), 16: lambda a, b: bool(a) or bool(b),
              25: min, 26: max}
    unary = {7: o.neg, 8: o.not_, 18: math.sqrt, 19: math.sin, 20: math.cos, 21: abs, 22: math.floor,
             23: math.exp, 24: math.log}
    stack: list[float] = []
    for op, arg in code:
        if op == OP_CONST:
            stack.append(arg)
        elif op in binary:
            b, a = stack.pop(), stack.pop()
            stack.append(float(binary[op](a, b)))
        else:
            stack.append(float(unary[op](stack.pop())))
    return stack[0]


@dataclass
class LSystem:
    """An L-system: axiom, productions, constants and how the turtle reads its symbols.

    Parameters
    ----------
    axiom : str
        Modules with constant parameters, e.g. ``"A(0, 3.0)"``.
    productions : list of str
        ABOP notation (module docstring).
    constants : dict, optional
        Names usable in every expression.
    actions : dict, optional
        Extra turtle meanings, ``{"A": "draw", "B": "move"}`` (names of :data:`ACTION_NAMES`);
        a symbol mapped to ``"none"`` is ignored by the turtle.
    name : str
        Used in error messages (the species).
    """

    axiom: str
    productions: list
    constants: dict = field(default_factory=dict)
    actions: dict = field(default_factory=dict)
    name: str = "L-system"

    def __post_init__(self):
        self.compiled = [parse_production(p, self.constants, f"{self.name}: production {i + 1}")
                         for i, p in enumerate(self.productions)]
        self.axiom_modules = [_constant_module(s, a, self.constants, f"{self.name}: axiom")
                              for s, a in _split_modules(self.axiom, f"{self.name}: axiom")]
        if not self.axiom_modules:
            raise LSystemError(f"{self.name}: the axiom is empty")
        table = np.zeros(N_SYMBOLS, dtype=np.int8)
        for ch, a in TURTLE_ACTIONS.items():
            table[ord(ch)] = a
        for ch, meaning in self.actions.items():
            if len(ch) != 1 or ord(ch) >= N_SYMBOLS:
                raise LSystemError(f"{self.name}: actions: {ch!r} is not one ASCII symbol")
            if meaning != "none" and meaning not in ACTION_NAMES:
                raise LSystemError(f"{self.name}: actions: {meaning!r} is not one of "
                                   f"{', '.join(sorted(ACTION_NAMES))}, none")
            table[ord(ch)] = 0 if meaning == "none" else ACTION_NAMES[meaning]
        self.action_table = table

    def derive(self, iterations: int, *, seed: int = 0, max_symbols: int = DEFAULT_MAX_SYMBOLS) -> "Strings":
        """The string after ``iterations`` derivation steps (one plant)."""
        return derive_many([self], np.zeros(1, np.int64), np.array([iterations]), np.array([seed]),
                           max_symbols=max_symbols)


# --- packing and running --------------------------------------------------------------------

def _offsets(counts) -> np.ndarray:
    """CSR offsets (n + 1,) int64 of consecutive blocks of ``counts`` entries."""
    out = np.zeros(len(counts) + 1, np.int64)
    np.cumsum(counts, out=out[1:])
    return out


@dataclass
class Strings:
    """Derived strings of many plants, end to end.

    Plant p's modules are ``offsets[p]:offsets[p+1]`` and their parameters, module after module
    (``npar`` of each), ``par[par_offsets[p]:par_offsets[p+1]]``: a module costs two bytes and
    eight per parameter (a plant's string is mostly brackets and one-parameter turns).
    """

    offsets: np.ndarray      # int64 (plants + 1,)
    sym: np.ndarray          # uint8 (n,) symbol codes (ASCII)
    npar: np.ndarray         # int8 (n,) parameters per module, at most MAX_PARAMS
    par_offsets: np.ndarray  # int64 (plants + 1,)
    par: np.ndarray          # float64 (sum of npar,)
    grammar: np.ndarray      # int64 (plants,) index into the systems
    action: np.ndarray       # int8 (systems, N_SYMBOLS)

    def lengths(self) -> np.ndarray:
        return np.diff(self.offsets)

    def plants(self, start: int, stop: int) -> "Strings":
        """Plants ``start … stop − 1`` alone (views of these arrays, offsets from 0)."""
        a, b = int(self.offsets[start]), int(self.offsets[stop])
        c, d = int(self.par_offsets[start]), int(self.par_offsets[stop])
        return Strings(self.offsets[start:stop + 1] - a, self.sym[a:b], self.npar[a:b],
                       self.par_offsets[start:stop + 1] - c, self.par[c:d], self.grammar[start:stop], self.action)

    def text(self, plant: int = 0, *, digits: int = 6) -> str:
        """The string of one plant in ABOP notation (parameters rounded to ``digits``)."""
        a, b = self.offsets[plant], self.offsets[plant + 1]
        q = int(self.par_offsets[plant])
        parts = []
        for s, n in zip(self.sym[a:b].tolist(), self.npar[a:b].tolist()):
            ch = chr(s)
            if n:
                ch += "(" + ",".join(f"{round(float(v), digits):g}" for v in self.par[q:q + n]) + ")"
                q += n
            parts.append(ch)
        return "".join(parts)


@dataclass
class Grammars:
    """The productions of many L-systems as :mod:`fractscape.kernels.lsystem`'s grammar arrays,
    with each system's axiom, turtle table (``action``) and name."""

    first: np.ndarray        # int32 (systems, N_SYMBOLS)
    count: np.ndarray        # int32 (systems, N_SYMBOLS)
    pred_npar: np.ndarray    # int8 (productions,)
    weight: np.ndarray       # float64 (productions,)
    cond: np.ndarray         # int64 (productions, 2)
    succ: np.ndarray         # int64 (productions, 2)
    succ_sym: np.ndarray     # uint8 (successor modules,)
    succ_npar: np.ndarray    # int8 (successor modules,)
    succ_expr: np.ndarray    # int32 (successor modules, MAX_PARAMS, 2)
    op: np.ndarray           # int8 (code,)
    arg: np.ndarray          # float64 (code,)
    action: np.ndarray       # int8 (systems, N_SYMBOLS)
    axioms: list             # per system: [(symbol, [parameter values])]
    names: list              # per system

    def __len__(self) -> int:
        return len(self.names)


def pack(systems) -> Grammars:
    """The kernels' arrays of ``systems`` (any iterable of :class:`LSystem`).

    Parameters
    ----------
    systems : iterable of LSystem
        The systems, in the order their index is given to :func:`derive_many`'s ``grammar``.

    Returns
    -------
    Grammars
        Per system a row of ``first`` and ``count`` (its productions of each predecessor symbol,
        sorted by symbol and then in the order written), the productions' conditions, weights and
        successors, all expression code in ``op`` and ``arg``, and each system's turtle table
        (``action``), axiom and name.

    Notes
    -----
    Systems are read one at a time and only their arrays are kept, so a generator of systems
    (``pack(v.lsystem() for v in variants)``) never holds their parsed productions all at once.
    """
    first, count, action = array("i"), array("i"), array("b")
    pred_npar, weight, cond, succ = array("b"), array("d"), array("q"), array("q")
    succ_sym, succ_npar, succ_expr = array("B"), array("b"), array("i")     # "i": code positions < 2³¹
    ops, args = array("b"), array("d")
    axioms, names = [], []

    def emit(code):
        start = len(ops)
        for op, arg in code:
            ops.append(op)
            args.append(arg)
        return start, len(ops)

    for system in systems:
        first_g, count_g = [0] * N_SYMBOLS, [0] * N_SYMBOLS
        order = sorted(range(len(system.compiled)), key=lambda i: (ord(system.compiled[i].predecessor), i))
        for i in order:
            p = system.compiled[i]
            s = ord(p.predecessor)
            if count_g[s] == 0:
                first_g[s] = len(pred_npar)
            count_g[s] += 1
            cond.extend(emit(p.condition))
            s0 = len(succ_sym)
            for symbol, codes in p.successor:
                succ_sym.append(ord(symbol))
                succ_npar.append(len(codes))
                for c in codes:
                    succ_expr.extend(emit(c))
                succ_expr.extend((0, 0) * (MAX_PARAMS - len(codes)))
            pred_npar.append(len(p.formals))
            weight.append(p.weight)
            succ.extend((s0, len(succ_sym)))
        first.extend(first_g)
        count.extend(count_g)
        action.extend(system.action_table.tolist())
        axioms.append(system.axiom_modules)
        names.append(system.name)

    def arr(values, dtype, *shape):
        return np.array(values, dtype).reshape(-1, *shape)

    return Grammars(first=arr(first, np.int32, N_SYMBOLS), count=arr(count, np.int32, N_SYMBOLS),
                    pred_npar=arr(pred_npar, np.int8), weight=arr(weight, np.float64), cond=arr(cond, np.int64, 2),
                    succ=arr(succ, np.int64, 2), succ_sym=arr(succ_sym, np.uint8), succ_npar=arr(succ_npar, np.int8),
                    succ_expr=arr(succ_expr, np.int32, MAX_PARAMS, 2), op=arr(ops, np.int8),
                    arg=arr(args, np.float64), action=arr(action, np.int8, N_SYMBOLS), axioms=axioms, names=names)


def derive_many(systems, grammar, iterations, seeds, *, max_symbols: int = DEFAULT_MAX_SYMBOLS,
                labels: list[str] | None = None, check_stop=None) -> Strings:
    """Derive many plants at once: plant p uses ``systems[grammar[p]]`` for ``iterations[p]`` steps.

    Parameters
    ----------
    systems : list of LSystem or Grammars
        The systems, or their :func:`pack`.
    grammar : (plants,) int array_like
        Index into ``systems`` of each plant.
    iterations : (plants,) int array_like
        Derivation steps of each plant.
    seeds : (plants,) int array_like
        Seed of each plant's ``rand()`` draws.
    max_symbols : int, optional
        Most modules of all plants together after any iteration.
    labels : list of str, optional
        Name of each plant for the error message, instead of its system's name.
    check_stop : callable, optional
        Called with no arguments before each iteration (a cancelled run stops there).

    Returns
    -------
    Strings
        The derived strings of all plants, end to end, in plant order, with the systems' turtle
        tables.

    Raises
    ------
    LSystemError
        As soon as the plants together would exceed ``max_symbols`` modules, naming the plant's
        system (or ``labels[p]``) with the most of them and the iteration.
    """
    from ..kernels import lsystem as k

    g = systems if isinstance(systems, Grammars) else pack(systems)
    grammar = np.ascontiguousarray(grammar, np.int64)
    iterations = np.asarray(iterations, np.int64)
    seeds = np.ascontiguousarray(seeds, np.int64)
    heads = [g.axioms[i] for i in grammar.tolist()]
    offsets = _offsets([len(h) for h in heads])
    par_offsets = _offsets([sum(len(v) for _, v in h) for h in heads])
    sym = np.array([ord(s) for h in heads for s, _ in h], np.uint8)
    npar = np.array([len(v) for h in heads for _, v in h], np.int8)
    par = np.array([x for h in heads for _, v in h for x in v], np.float64)
    del heads
    counts = np.empty(grammar.size, np.int64)
    par_counts = np.empty(grammar.size, np.int64)
    for it in range(int(iterations.max(initial=0))):
        if check_stop is not None:
            check_stop()
        active = iterations > it
        k.count_step(sym, par, npar, offsets, par_offsets, grammar, seeds, active, it, g.first, g.count,
                     g.pred_npar, g.weight, g.cond, g.succ, g.succ_npar, g.op, g.arg, counts, par_counts)
        total = int(counts.sum())
        if total > max_symbols:
            names = labels if labels else [g.names[i] for i in grammar]
            share: dict[str, int] = {}
            for name, n in zip(names, counts.tolist()):
                share[name] = share.get(name, 0) + n
            worst = max(share, key=lambda name: (share[name], name))
            raise LSystemError(
                f"{worst}: the L-systems grow to {total:,} symbols at iteration {it + 1} ({share[worst]:,} of "
                f"them from {worst}), more than max_symbols = {max_symbols:,}; use fewer iterations or raise the cap")
        new_offsets, new_par_offsets = _offsets(counts), _offsets(par_counts)
        new_sym = np.empty(total, np.uint8)
        new_npar = np.empty(total, np.int8)
        new_par = np.empty(int(new_par_offsets[-1]))
        k.write_step(sym, par, npar, offsets, par_offsets, grammar, seeds, active, it, g.first, g.count,
                     g.pred_npar, g.weight, g.cond, g.succ, g.succ_sym, g.succ_npar, g.succ_expr, g.op, g.arg,
                     new_offsets, new_par_offsets, new_sym, new_par, new_npar)
        offsets, par_offsets, sym, par, npar = new_offsets, new_par_offsets, new_sym, new_par, new_npar
    return Strings(offsets, sym, npar, par_offsets, par, grammar, g.action)


@dataclass
class Geometry:
    """Turtle output of many plants; per-plant slices by ``seg_offsets`` and ``leaf_offsets``.

    Positions are in each plant's own frame (its base at the origin); ``seg_parent`` and
    ``leaf_parent`` are indices within the plant (−1: none). Orders, depths and parents count
    within one plant, so they are int32 (int64 only for a plant of 2³¹ modules or more).
    """

    seg_offsets: np.ndarray
    seg_start: np.ndarray     # (S, 3)
    seg_end: np.ndarray       # (S, 3)
    seg_width: np.ndarray     # (S,) the turtle's width (a radius, metres for plants)
    seg_order: np.ndarray     # (S,) branch order: open brackets
    seg_depth: np.ndarray     # (S,) segments from the base, itself included
    seg_parent: np.ndarray    # (S,)
    leaf_offsets: np.ndarray
    leaf_pos: np.ndarray
    leaf_dir: np.ndarray
    leaf_up: np.ndarray
    leaf_size: np.ndarray
    leaf_parent: np.ndarray

    def plant(self, p: int) -> dict:
        """The arrays of plant ``p`` (views)."""
        a, b = self.seg_offsets[p], self.seg_offsets[p + 1]
        c, d = self.leaf_offsets[p], self.leaf_offsets[p + 1]
        return {"start": self.seg_start[a:b], "end": self.seg_end[a:b], "width": self.seg_width[a:b],
                "order": self.seg_order[a:b], "depth": self.seg_depth[a:b], "parent": self.seg_parent[a:b],
                "leaf_pos": self.leaf_pos[c:d], "leaf_dir": self.leaf_dir[c:d], "leaf_up": self.leaf_up[c:d],
                "leaf_size": self.leaf_size[c:d], "leaf_parent": self.leaf_parent[c:d]}


#: the turtle's starting frame for plants: heading up, left west→… (H × L = U)
UPRIGHT = (np.array([0.0, 0.0, 1.0]), np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0]))
#: the frame for plane curves in x–y: heading east, left north, up out of the plane
PLANAR = (np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0]), np.array([0.0, 0.0, 1.0]))


def interpret_many(strings: Strings, *, step, angle_deg, width=0.0, width_factor: float = 0.7,
                   frame=UPRIGHT) -> Geometry:
    """Turtle geometry of every plant (:func:`fractscape.kernels.turtle.interpret`).

    Parameters
    ----------
    strings : Strings
        The derived strings (:func:`derive_many`).
    step : float or (plants,) float array
        Length of a move or drawn segment whose module has no parameter.
    angle_deg : float or (plants,) float array
        Turn in degrees of a turning module (yaw, pitch, roll) that has no parameter.
    width : float or (plants,) float array, optional
        The turtle's starting width (a radius, metres for plants).
    width_factor : float, optional
        ``!`` without a parameter multiplies the width by this.
    frame : (3,) float arrays (heading, left, up), optional
        The turtle's starting frame: :data:`UPRIGHT` (heading up) or :data:`PLANAR`.

    Returns
    -------
    Geometry
        Every plant's segments and leaves, plant p's at ``seg_offsets[p]:seg_offsets[p + 1]`` and
        ``leaf_offsets[p]:leaf_offsets[p + 1]``, positions in the plant's own frame (its base at the
        origin); orders, depths and parents int32 (int64 for a plant of 2³¹ modules or more).
    """
    from ..kernels import turtle as t

    plants = strings.grammar.size
    per_plant = [np.broadcast_to(np.asarray(v, np.float64), (plants,)).copy() for v in (step, angle_deg, width)]
    n_seg = np.empty(plants, np.int64)
    n_leaf = np.empty(plants, np.int64)
    deepest = np.empty(plants, np.int64)
    t.count_geometry(strings.sym, strings.offsets, strings.grammar, strings.action, n_seg, n_leaf, deepest)
    seg_offsets, leaf_offsets = _offsets(n_seg), _offsets(n_leaf)
    S, L = int(seg_offsets[-1]), int(leaf_offsets[-1])
    index = np.int32 if strings.lengths().max(initial=0) < 2 ** 31 else np.int64
    out = Geometry(seg_offsets, np.empty((S, 3)), np.empty((S, 3)), np.empty(S), np.empty(S, index),
                   np.empty(S, index), np.empty(S, index), leaf_offsets, np.empty((L, 3)), np.empty((L, 3)),
                   np.empty((L, 3)), np.empty(L), np.empty(L, index))
    h, lv, u = (np.asarray(v, np.float64) for v in frame)
    t.interpret(strings.sym, strings.par, strings.npar, strings.offsets, strings.par_offsets, strings.grammar,
                strings.action,
                per_plant[0], per_plant[1], per_plant[2], float(width_factor), h, lv, u, seg_offsets,
                leaf_offsets, deepest, out.seg_start, out.seg_end, out.seg_width, out.seg_order, out.seg_depth,
                out.seg_parent, out.leaf_pos, out.leaf_dir, out.leaf_up, out.leaf_size, out.leaf_parent)
    return out
