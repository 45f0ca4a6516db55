"""Parallel rewriting of parametric L-systems (ABOP ch. 1.10; thesis 2.2, 4.1).

Strings are arrays, not Python text: a module is a symbol code (``sym``, uint8: symbols are
ASCII), its parameter count (``npar``, int8, at most :data:`MAX_PARAMS`) and its parameters,
which lie end to end in ``par`` (float64; module after module, so a module without
parameters takes no room). Many plants are rewritten at once: their strings lie end to end,
plant ``p`` occupying modules ``offsets[p]:offsets[p + 1]`` and parameters
``par_offsets[p]:par_offsets[p + 1]`` (CSR); a kernel walks a plant's modules in order and
finds each module's parameters by the running sum of ``npar``. One derivation step is two
kernels, each a ``prange`` over plants: :func:`count_step` measures every plant's next string
(modules and parameters), the caller takes the prefix sums (and checks the symbol cap), then
:func:`write_step` writes each plant into its own slices. A plant never writes outside its
slices, so the step is race-free, and every random choice is a hash of (plant seed,
iteration, module position, draw), so the result does not depend on the thread count.

Grammar arrays (built by :mod:`fractscape.vegetation.lsystem` from the productions' text):

* ``first[g, s]``, ``count[g, s]``: the productions of grammar ``g`` whose predecessor is
  symbol ``s`` are ``first … first + count − 1``, in declaration order;
* per production ``p``: ``pred_npar[p]`` formal parameters, ``weight[p]`` (stochastic
  weight; 0 for a deterministic production), condition code ``cond[p, 0]:cond[p, 1]`` (empty: always true), successor modules
  ``succ[p, 0]:succ[p, 1]``;
* per successor module ``m``: ``succ_sym[m]``, ``succ_npar[m]`` and for each parameter
  ``i`` its code ``succ_expr[m, i, 0]:succ_expr[m, i, 1]``;
* ``op``, ``arg``: the code of every expression, in reverse Polish notation (see ``OP_*``).

A module's productions are tried in declaration order (ABOP, cpfg): the first deterministic
one whose parameter count matches and whose condition holds applies; when the first match is
stochastic (``weight > 0``), one of the matching stochastic productions is drawn with
probability proportional to its weight; no match: the module is copied unchanged (identity).
"""

from __future__ import annotations

import math

import numpy as np
from numba import prange

from .._jit import helper, kernel
from .._rng import hash4, uniform01

__all__ = ["MAX_PARAMS", "STACK", "OP_RAND", "evaluate", "applies", "choose_production", "count_step", "write_step"]

MAX_PARAMS = 4
STACK = 32          # deepest expression stack the compiler admits

# expression opcodes (reverse Polish): push a constant or a parameter, then operators
OP_CONST, OP_PARAM = 0, 1
OP_ADD, OP_SUB, OP_MUL, OP_DIV, OP_POW = 2, 3, 4, 5, 6
OP_NEG, OP_NOT = 7, 8
OP_LT, OP_LE, OP_GT, OP_GE, OP_EQ, OP_NE, OP_AND, OP_OR = 9, 10, 11, 12, 13, 14, 15, 16
OP_RAND = 17                                   # uniform on [−1, 1): ξ of eq. (8)
OP_SQRT, OP_SIN, OP_COS, OP_ABS, OP_FLOOR, OP_EXP, OP_LOG = 18, 19, 20, 21, 22, 23, 24
OP_MIN, OP_MAX = 25, 26

_STREAM_CHOICE = 0x4C53_0001
_STREAM_RAND = 0x4C53_0002
_CONDITION_DRAWS = 1 << 20      # rand() in a condition draws apart from the successor's


@helper()
def evaluate(op, arg, start, end, params, npar, seed, iteration, position, draw, stack):
    """Value of the expression ``op/arg[start:end]`` for a module with ``params``.

    Parameters
    ----------
    op : (code,) int8 array
        Opcodes of every expression, in reverse Polish notation (``OP_*``).
    arg : (code,) float64 array
        Each opcode's argument: the constant of ``OP_CONST``, the parameter index of ``OP_PARAM``.
    start, end : int
        The expression's code, ``op[start:end]``.
    params : float64 array
        The module's parameters.
    npar : int
        How many of them there are; a parameter index ≥ ``npar`` reads 0.
    seed : int
        The plant's seed.
    iteration : int
        The derivation step.
    position : int
        The module's position in its plant's string.
    draw : int
        Number of the next ``rand()`` call of this module's rewriting, so that each call gets its
        own deviate.
    stack : (STACK,) float64 array
        Scratch.

    Returns
    -------
    value : float
        The expression's value.
    draw : int
        The next draw: ``draw`` plus the ``rand()`` calls made.

    Notes
    -----
    ``rand()`` (``OP_RAND``) is uniform on [−1, 1) (ξ of eq. (8)), a hash of (seed, iteration,
    position, draw). Comparisons and logic give 1.0 for true and 0.0 for false; a value is true
    when it is not 0.
    """
    top = 0
    for k in range(start, end):
        o = op[k]
        if o == OP_CONST:
            stack[top] = arg[k]
            top += 1
        elif o == OP_PARAM:
            i = int(arg[k])
            stack[top] = params[i] if i < npar else 0.0
            top += 1
        elif o == OP_RAND:
            h = hash4(seed, _STREAM_RAND + iteration, position, draw)
            draw += 1
            stack[top] = 2.0 * uniform01(h) - 1.0
            top += 1
        elif o <= OP_POW or (OP_LT <= o <= OP_OR) or o >= OP_MIN:
            b = stack[top - 1]
            a = stack[top - 2]
            top -= 1
            if o == OP_ADD:
                r = a + b
            elif o == OP_SUB:
                r = a - b
            elif o == OP_MUL:
                r = a * b
            elif o == OP_DIV:
                r = a / b
            elif o == OP_POW:
                r = a ** b
            elif o == OP_LT:
                r = 1.0 if a < b else 0.0
            elif o == OP_LE:
                r = 1.0 if a <= b else 0.0
            elif o == OP_GT:
                r = 1.0 if a > b else 0.0
            elif o == OP_GE:
                r = 1.0 if a >= b else 0.0
            elif o == OP_EQ:
                r = 1.0 if a == b else 0.0
            elif o == OP_NE:
                r = 1.0 if a != b else 0.0
            elif o == OP_AND:
                r = 1.0 if (a != 0.0 and b != 0.0) else 0.0
            elif o == OP_OR:
                r = 1.0 if (a != 0.0 or b != 0.0) else 0.0
            elif o == OP_MIN:
                r = min(a, b)
            else:
                r = max(a, b)
            stack[top - 1] = r
        else:
            a = stack[top - 1]
            if o == OP_NEG:
                r = -a
            elif o == OP_NOT:
                r = 1.0 if a == 0.0 else 0.0
            elif o == OP_SQRT:
                r = math.sqrt(a)
            elif o == OP_SIN:
                r = math.sin(a)
            elif o == OP_COS:
                r = math.cos(a)
            elif o == OP_ABS:
                r = abs(a)
            elif o == OP_FLOOR:
                r = math.floor(a)
            elif o == OP_EXP:
                r = math.exp(a)
            else:
                r = math.log(a)
            stack[top - 1] = r
    return stack[0], draw


@helper()
def applies(p, params, npar, pred_npar, cond, op, arg, seed, iteration, position, stack):
    """Whether production ``p`` matches a module: same parameter count and its condition holds.

    Parameters
    ----------
    p : int
        Index of the production.
    params : float64 array
        The module's parameters.
    npar : int
        The module's parameter count.
    pred_npar : (productions,) int8 array
        Formal parameters of each production's predecessor.
    cond : (productions, 2) int64 array
        Each production's condition code ``cond[p, 0]:cond[p, 1]`` (empty: always true).
    op, arg : (code,) int8 and float64 arrays
        Expression code (:func:`evaluate`).
    seed, iteration, position : int
        The plant's seed, the derivation step and the module's position, which key ``rand()``.
    stack : (STACK,) float64 array
        Scratch.

    Returns
    -------
    bool
        True when ``pred_npar[p]`` equals ``npar`` and the condition is empty or not 0.

    Notes
    -----
    A condition's ``rand()`` calls are numbered from 2²⁰, apart from the successor's.
    """
    if pred_npar[p] != npar:
        return False
    if cond[p, 1] <= cond[p, 0]:
        return True
    value, _ = evaluate(op, arg, cond[p, 0], cond[p, 1], params, npar, seed, iteration, position,
                        _CONDITION_DRAWS, stack)
    return value != 0.0


@helper()
def choose_production(s, params, npar, g, first, count, pred_npar, weight, cond, op, arg,
                      seed, iteration, position, stack):
    """Index of the production applied to one module, or −1 for the identity.

    Parameters
    ----------
    s : int
        The module's symbol code.
    params : float64 array
        The module's parameters.
    npar : int
        The module's parameter count.
    g : int
        The plant's grammar.
    first, count : (systems, N_SYMBOLS) int32 arrays
        Grammar ``g``'s productions for symbol ``s`` are ``first[g, s]`` … ``first[g, s] +
        count[g, s] − 1``, in declaration order.
    pred_npar : (productions,) int8 array
        Formal parameters of each production's predecessor.
    weight : (productions,) float64 array
        Stochastic weight of each production; 0 for a deterministic one.
    cond : (productions, 2) int64 array
        Each production's condition code (:func:`applies`).
    op, arg : (code,) int8 and float64 arrays
        Expression code (:func:`evaluate`).
    seed, iteration, position : int
        The plant's seed, the derivation step and the module's position, which key the draws.
    stack : (STACK,) float64 array
        Scratch.

    Returns
    -------
    int
        Index of the production, or −1 when none matches (the module is copied unchanged).

    Notes
    -----
    Productions are tried in declaration order. A deterministic one (weight 0) applies when
    it is the first that matches; a stochastic one (weight > 0, written ``-(w)->``) that
    matches first opens a draw among all matching stochastic productions, by weight (one
    uniform deviate keyed by (seed, iteration, position)).
    """
    n = count[g, s]
    if n == 0:
        return -1
    p0 = first[g, s]
    total = 0.0
    only = -1
    matches = 0
    for p in range(p0, p0 + n):
        if applies(p, params, npar, pred_npar, cond, op, arg, seed, iteration, position, stack):
            if weight[p] <= 0.0:
                if matches == 0:
                    return p
                continue
            total += weight[p]
            matches += 1
            only = p
    if matches <= 1:
        return only
    u = uniform01(hash4(seed, _STREAM_CHOICE + iteration, position, 0)) * total
    acc = 0.0
    for p in range(p0, p0 + n):
        if weight[p] > 0.0 and applies(p, params, npar, pred_npar, cond, op, arg, seed, iteration, position,
                                       stack):
            acc += weight[p]
            if u < acc:
                return p
    return only


@kernel(parallel=True)
def count_step(sym, par, npar, offsets, par_offsets, plant_grammar, plant_seed, plant_active, iteration,
               first, count, pred_npar, weight, cond, succ, succ_npar, op, arg, out_counts, out_par_counts):
    """Modules and parameters of every plant's string after one more derivation step.

    Parameters
    ----------
    sym : (n,) uint8 array
        Symbol code (ASCII) of every module of every plant, end to end.
    par : float64 array
        Parameters of every module, module after module.
    npar : (n,) int8 array
        Parameters per module, at most ``MAX_PARAMS``.
    offsets, par_offsets : (plants + 1,) int64 arrays
        Plant ``p``'s modules are ``offsets[p]:offsets[p + 1]``, its parameters
        ``par_offsets[p]:par_offsets[p + 1]`` (CSR).
    plant_grammar : (plants,) int64 array
        Each plant's grammar.
    plant_seed : (plants,) int64 array
        Each plant's seed.
    plant_active : (plants,) bool array
        Plants rewritten in this step; the others keep their string.
    iteration : int
        The derivation step.
    first, count, pred_npar, weight, cond
        Grammar arrays (:func:`choose_production`).
    succ : (productions, 2) int64 array
        Each production's successor modules ``succ[p, 0]:succ[p, 1]``.
    succ_npar : (successor modules,) int8 array
        Parameters of each successor module.
    op, arg : (code,) int8 and float64 arrays
        Expression code (:func:`evaluate`).
    out_counts, out_par_counts : (plants,) int64 arrays
        Output: modules and parameters of each plant's next string.

    Returns
    -------
    None
        The counts are written into ``out_counts`` and ``out_par_counts``.
    """
    for p in prange(offsets.size - 1):
        a, b = offsets[p], offsets[p + 1]
        if not plant_active[p]:
            out_counts[p] = b - a
            out_par_counts[p] = par_offsets[p + 1] - par_offsets[p]
            continue
        g = plant_grammar[p]
        stack = np.empty(STACK, dtype=np.float64)
        total = 0
        params = 0
        q0 = par_offsets[p]
        for j in range(a, b):
            n = npar[j]
            q = choose_production(sym[j], par[q0:q0 + n], n, g, first, count, pred_npar, weight, cond,
                                  op, arg, plant_seed[p], iteration, j - a, stack)
            q0 += n
            if q < 0:
                total += 1
                params += n
            else:
                total += succ[q, 1] - succ[q, 0]
                for m in range(succ[q, 0], succ[q, 1]):
                    params += succ_npar[m]
        out_counts[p] = total
        out_par_counts[p] = params


@kernel(parallel=True)
def write_step(sym, par, npar, offsets, par_offsets, plant_grammar, plant_seed, plant_active, iteration,
               first, count, pred_npar, weight, cond, succ, succ_sym, succ_npar, succ_expr, op, arg,
               new_offsets, new_par_offsets, new_sym, new_par, new_npar):
    """Write every plant's next string into ``new_*[new_offsets[p]:new_offsets[p + 1]]``.

    Parameters
    ----------
    sym, par, npar, offsets, par_offsets, plant_grammar, plant_seed, plant_active, iteration
        The current strings and plants, as for :func:`count_step`.
    first, count, pred_npar, weight, cond
        Grammar arrays (:func:`choose_production`).
    succ : (productions, 2) int64 array
        Each production's successor modules ``succ[p, 0]:succ[p, 1]``.
    succ_sym : (successor modules,) uint8 array
        Symbol of each successor module.
    succ_npar : (successor modules,) int8 array
        Parameters of each successor module.
    succ_expr : (successor modules, MAX_PARAMS, 2) int32 array
        Code ``succ_expr[m, i, 0]:succ_expr[m, i, 1]`` of parameter ``i`` of successor module ``m``.
    op, arg : (code,) int8 and float64 arrays
        Expression code (:func:`evaluate`).
    new_offsets, new_par_offsets : (plants + 1,) int64 arrays
        Where each plant's next modules and parameters go: the prefix sums of
        :func:`count_step`'s counts.
    new_sym : uint8 array
        Output: symbol of every module of the next strings.
    new_par : float64 array
        Output: parameters of the next strings; plant ``p``'s go into
        ``new_par[new_par_offsets[p]:new_par_offsets[p + 1]]``.
    new_npar : int8 array
        Output: parameter count of every module of the next strings.

    Returns
    -------
    None
        The strings are written into ``new_sym``, ``new_npar`` and ``new_par``.

    Notes
    -----
    A module without a matching production, and every module of an inactive plant, is copied
    unchanged. The ``rand()`` draws of one module's successor are numbered from 0 across all its
    parameters.
    """
    for p in prange(offsets.size - 1):
        a, b = offsets[p], offsets[p + 1]
        k = new_offsets[p]
        kp = new_par_offsets[p]
        q0 = par_offsets[p]
        g = plant_grammar[p]
        seed = plant_seed[p]
        stack = np.empty(STACK, dtype=np.float64)
        for j in range(a, b):
            n = npar[j]
            params = par[q0:q0 + n]
            q0 += n
            q = -1
            if plant_active[p]:
                q = choose_production(sym[j], params, n, g, first, count, pred_npar, weight, cond,
                                      op, arg, seed, iteration, j - a, stack)
            if q < 0:
                new_sym[k] = sym[j]
                new_npar[k] = n
                for i in range(n):
                    new_par[kp + i] = params[i]
                k += 1
                kp += n
                continue
            draw = 0
            for m in range(succ[q, 0], succ[q, 1]):
                new_sym[k] = succ_sym[m]
                new_npar[k] = succ_npar[m]
                for i in range(succ_npar[m]):
                    value, draw = evaluate(op, arg, succ_expr[m, i, 0], succ_expr[m, i, 1], params, n,
                                           seed, iteration, j - a, draw, stack)
                    new_par[kp] = value
                    kp += 1
                k += 1
