"""State-action maps as plain C99 for a robot: one header, one source, no heap.

Every kind of map the project makes is written: the plain map (Eq. 2.2), VQ maps (Fig. 3.6),
multi-layered (DLVQ) tables (Eq. 4.8) and partitioned maps (Eq. 4.14), nested as they are in
Python. The map's data is one ``static const uint8_t`` bit string, the leaves' fields one
after another in the order Python's ``tobytes`` writes them (a partitioned map: its slabs in
order, without padding between them), so the array has ceil(size_bits / 8) bytes. nu, epsilon,
kappa and iota are integer code with the grid's constants folded in, as Sec. 3.3 counts them.

    int <prefix>_action(uint32_t state_index)   the map's action, -1 for an index outside it
    int32_t <prefix>_state_index(const float *x, int *mirrored)
                                                 the stored state of an observation, -1 outside
    int <prefix>_decide(const float *x)          the action to take at x (mirror undone)

The quantiser repeats ``Grid.index`` (and its ``clip``) in double precision on the float
observation: uniform axes by floor((x - low) * cells / span), uneven ones (and every axis of
a ``search`` quantiser, the scoring map's, as its simulator reads cells) by a binary search
over a static edges table, periodic axes wrapped as numpy's ``mod`` does; the observation's
coordinates may come in another order than the grid's axes (``inputs``). A NaN coordinate, or
an infinite angle, is outside (-1) whatever the axis's ends. Constants are written as C99
hexadecimal floats, so both sides compute with the same doubles. A mirror
(the Acrobot map, Sec. 5.3.1) stores only the cells whose first axis is in its lower half; a
cell in the upper half is read as its mirror cell (every axis index k -> n_k - 1 - k) with the
action mapped back through ``mirror_actions`` -- what ``acrobot_grid.torque_index`` does.

``check_c`` compiles the written files with a driver (``build_probe``) under gcc and tcc and
compares every state's action (or a sample's) and random observations' cells and decisions
with Python's map and quantiser, a million states in about a second of C.
"""
from __future__ import annotations

import re
import shutil
import subprocess
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .baselines.peers import LearnedTreePolicy
from .grid import Axis, Grid
from .kdtree import KDTreeMap, from_learned
from .samap import StateActionMap, bits_per_action
from .tasks import acrobot_grid as ag
from .tasks import puddle
from .tasks.acrobot import TORQUES
from .tasks.ball import BallGrid
from .tasks.scoring import ScoringGrid
from .vq.blocking import Blocking, strides
from .vq.multilayer import PlainTable, QuantisedTable, from_vqmap, to_bits
from .vq.partition import PartitionedMap
from .vq.vqmap import VQMap

MAX_FIELD_BITS = 24     # a field spans at most 4 bytes: 7 bits of offset + 24 + 1 spare

# where a non-periodic axis puts a point beyond its ends
OPEN = "open"           # outside the grid: [low, high), as Grid.index
CLOSED = "closed"       # [low, high]: the upper end is in the last cell (Table 5.3's velocities)
CLIP = "clip"           # the nearest cell, as Grid.index(clip=True) (the puddle world's walls)
ENDS = (OPEN, CLOSED, CLIP)


@dataclass(frozen=True)
class Quantiser:
    """From a continuous observation to a state index.

    ``ends`` is one of OPEN / CLOSED / CLIP per axis (ignored on periodic axes). With
    ``mirror_actions`` the map stores only the lower half of the first axis (which must have
    an even number of cells) and ``mirror_actions[a]`` is the action a means on the mirror side.
    ``inputs[k]`` is the observation coordinate axis k reads (default: coordinates in
    ``grid``'s axis order); with ``search`` every axis, a uniform one too, finds its cell by a
    binary search over its edges (``Axis.interval(search=True)``).
    """

    grid: Grid
    ends: tuple[str, ...] = ()
    mirror_actions: tuple[int, ...] | None = None
    inputs: tuple[int, ...] = ()
    search: bool = False

    def __post_init__(self):
        ends = tuple(self.ends) or (OPEN,) * self.grid.ndim
        if len(ends) != self.grid.ndim or any(e not in ENDS for e in ends):
            raise ValueError(f"ends must give one of {ENDS} for each of {self.grid.ndim} axes, "
                             f"got {self.ends}")
        object.__setattr__(self, "ends", ends)
        inputs = tuple(int(k) for k in self.inputs) or tuple(range(self.grid.ndim))
        if sorted(inputs) != list(range(self.grid.ndim)):
            raise ValueError(f"inputs must order the {self.grid.ndim} observation coordinates, "
                             f"got {self.inputs}")
        object.__setattr__(self, "inputs", inputs)
        if self.mirror_actions is not None:
            if self.grid.shape[0] % 2:
                raise ValueError(f"a mirrored grid needs an even first axis, got {self.grid.shape}")
            object.__setattr__(self, "mirror_actions", tuple(int(a) for a in self.mirror_actions))

    @property
    def stored_shape(self) -> tuple[int, ...]:
        shape = self.grid.shape
        return (shape[0] // 2,) + shape[1:] if self.mirror_actions is not None else shape

    @property
    def n_states(self) -> int:
        return int(np.prod(self.stored_shape))

    @property
    def observed_axes(self) -> tuple[Axis, ...]:
        """The axes in the observation's order: observation coordinate j is on axis
        ``observed_axes[j]``."""
        return tuple(self.grid.axes[self.inputs.index(j)] for j in range(self.grid.ndim))

    def searched(self, axis: Axis) -> bool:
        return self.search or not axis.is_uniform

    def index(self, points) -> tuple[np.ndarray, np.ndarray]:
        """(stored state index, mirrored) of each point, -1 outside: what the C quantiser
        computes, by ``Grid``'s own interval rule."""
        points = np.asarray(points, dtype=np.float64)
        multi, outside = [], np.zeros(points.shape[:-1], dtype=bool)
        for k, (axis, end) in enumerate(zip(self.grid.axes, self.ends)):
            x = points[..., self.inputs[k]]
            with np.errstate(invalid="ignore"):
                idx = axis.interval(x, self.search)
                wrapped = np.mod(x, 1.0) if axis.periodic else x
            outside |= np.isnan(wrapped)        # NaN, or an infinite angle
            if end == CLOSED and not axis.periodic:
                idx = np.where(x == axis.high, axis.size - 1, idx)
            if end == CLIP:
                idx = np.clip(idx, 0, axis.size - 1)
            outside |= (idx < 0) | (idx >= axis.size)
            multi.append(np.clip(idx, 0, axis.size - 1))
        multi = np.stack(multi, axis=-1)
        mirrored = np.zeros(outside.shape, dtype=bool)
        if self.mirror_actions is not None:
            mirrored = multi[..., 0] >= self.grid.shape[0] // 2
            multi = np.where(mirrored[..., None], np.array(self.grid.shape) - 1 - multi, multi)
        flat = multi @ strides(self.stored_shape)
        return np.where(outside, -1, flat), mirrored & ~outside


def puddle_quantiser(n: int) -> Quantiser:
    """(y, x) on the unit square; a point on a wall is in the nearest cell, as the simulator
    reads it (min(n - 1, int(x n)))."""
    return Quantiser(puddle.grid(n), (CLIP, CLIP))


def acrobot_quantiser(grid: ag.AcrobotGrid) -> Quantiser:
    """(theta1, theta2, dtheta1, dtheta2) in rad and rad/s on the full grid: angles wrap,
    velocities are in the closed intervals of Table 5.3, theta1 >= 180 deg reads the mirror
    cell with the torque negated (``acrobot_grid.cell_of`` and ``torque_index``). cell_of
    divides by the cell width where Grid multiplies by cells / span; the two can differ only
    for a point within rounding of a cell edge (the test finds none in 3,000 random points)."""
    v1, v2 = grid.velocity_limits
    full = Grid((Axis("theta1", np.linspace(0.0, 2 * np.pi, grid.n_theta1 + 1), True),
                 Axis("theta2", np.linspace(0.0, 2 * np.pi, grid.n_theta2 + 1), True),
                 Axis("dtheta1", np.linspace(-v1, v1, grid.n_dtheta1 + 1)),
                 Axis("dtheta2", np.linspace(-v2, v2, grid.n_dtheta2 + 1))))
    return Quantiser(full, (OPEN, OPEN, CLOSED, CLOSED),
                     mirror_actions=tuple(len(TORQUES) - 1 - a for a in range(len(TORQUES))))


def ball_quantiser(grid: BallGrid) -> Quantiser:
    """(x, y, theta, r, phi) in mm and deg: theta wraps, r's intervals are uneven (Eq. 6.2)."""
    return Quantiser(grid.grid)


# the robots' order in a scoring observation (continuous_index8's arguments) against the
# 8-D map's axis order x1, x2, y1, y2, theta1, theta2, r, phi (Eq. 6.20)
SCORING_OBSERVATION = ("x1", "y1", "theta1", "x2", "y2", "theta2", "r", "phi")


def scoring_quantiser(grid: ScoringGrid) -> Quantiser:
    """The 8-D scoring map's cells (Sec. 6.4.6) of an observation (x1, y1, theta1, x2, y2,
    theta2, r, phi) in mm and deg: Robot1's pose, Robot2's pose, the ball as Robot2 sees it,
    in the order ``tasks.scoring.continuous_index8`` (the simulator's 8-D lookup) takes them,
    and by its rule: a binary search over every axis's edges (``robocup.interval``), so a
    point within rounding below an x, y or theta edge is in the lower cell as there, where
    floor((x - low) * cells / span) would round up into the upper one (a float x in
    [-2.3e-13, 0) on the thesis grid, for one).
    The ends, each as the simulator has them:
    - x, y: [-2100, 2100) x [-1350, 1350), open: a robot off the field (or on the line
      x = 2100 or y = 1350) is outside, -1, where the simulator makes both robots stay;
    - theta: any angle, wrapped by (theta + 180) mod 360 - 180 with the sign of 360 (Python's
      and numpy's mod), as the simulator wraps it;
    - r, phi: Table 6.10's [150, 3150) x [-95, 95), open: a ball Robot2 does not see is
      outside, -1 (no robot is then Robot2).
    One case differs, unreachable from float observations: a double angle within 3e-14 deg
    below an odd multiple of 180 wraps to 180.0 by rounding; the simulator reads that as
    outside, this quantiser (Grid's periodic rule) as the last theta cell. A NaN, or an
    infinite angle, is outside here; the simulator never makes one."""
    ex, ey, et, er, ep = grid.edges5()
    axes = {"x1": Axis("x1", ex), "x2": Axis("x2", ex), "y1": Axis("y1", ey),
            "y2": Axis("y2", ey), "theta1": Axis("theta1", et, True),
            "theta2": Axis("theta2", et, True), "r": Axis("r", er), "phi": Axis("phi", ep)}
    order = ("x1", "x2", "y1", "y2", "theta1", "theta2", "r", "phi")       # Eq. 6.20
    return Quantiser(Grid(tuple(axes[a] for a in order)),
                     inputs=tuple(SCORING_OBSERVATION.index(a) for a in order), search=True)


# ----------------------------------------------------------------------------- the map's bits
def as_table(samap):
    """The map as the tree the C code mirrors: plain and VQ maps become tables (Eq. 4.8 with
    one layer); partitioned maps keep their slabs."""
    if isinstance(samap, StateActionMap):
        return PlainTable(samap.actions, samap.n_actions)
    if isinstance(samap, VQMap):
        return from_vqmap(samap)
    if isinstance(samap, (PlainTable, QuantisedTable, KDTreeMap)):
        return samap
    if isinstance(samap, LearnedTreePolicy):      # the puddle CART peer: the same bits
        return from_learned(samap)
    if isinstance(samap, PartitionedMap):
        return PartitionedMap(samap.partition, [as_table(s) for s in samap.submaps])
    raise TypeError(f"cannot export a {type(samap).__name__}")


def map_bits(samap) -> np.ndarray:
    """The map's data as one bit sequence (uint8 0/1): ``size_bits`` of them."""
    node = as_table(samap)
    if isinstance(node, PartitionedMap):
        parts = [map_bits(s) for s in node.submaps]
        return np.concatenate(parts) if parts else np.zeros(0, dtype=np.uint8)
    if isinstance(node, KDTreeMap):
        return node.to_bits()
    return to_bits(node)


def n_actions_of(samap) -> int:
    node = as_table(samap)
    if isinstance(node, PartitionedMap):
        return max(n_actions_of(s) for s in node.submaps)
    if isinstance(node, KDTreeMap):
        return node.n_actions
    return int(node.n_symbols)


# ----------------------------------------------------------------------------- C code
def _hex(x: float) -> str:
    return float(x).hex()


def _times(expr: str, factor: int) -> str:
    return expr if factor == 1 else f"({expr}) * {factor}u"


def _minus(var: str, low: float) -> str:
    """var - low, written without a double minus (the same double either way)."""
    return f"{var} + {_hex(-low)}" if low < 0 else f"{var} - {_hex(low)}"


def _index_terms(blocking: Blocking, var: str):
    """C expressions of nu(i) and epsilon(i) (Eq. 3.10-3.11), constant terms folded."""
    nu, eps = [], []
    for m_stride, size, w, b_stride, w_stride in zip(strides(blocking.shape), blocking.shape,
                                                     blocking.widths,
                                                     strides(blocking.blocks_shape),
                                                     strides(blocking.widths)):
        coord = f"{var} / {m_stride}u" if m_stride > 1 else var
        if m_stride * size < blocking.n_states:
            coord = f"({coord}) % {size}u"
        if w < size:
            nu.append(_times(f"({coord}) / {w}u" if w > 1 else coord, b_stride))
        if w > 1:
            eps.append(_times(f"({coord}) % {w}u" if w < size else coord, w_stride))
    return " + ".join(nu) or "0u", " + ".join(eps) or "0u"


@dataclass
class _Writer:
    prefix: str
    pos_type: str
    functions: list = field(default_factory=list)
    offset: int = 0

    def emit(self, node) -> str:
        """Write the C function reading ``node``'s entry i; return its name."""
        name = f"{self.prefix}_t{len(self.functions)}"
        self.functions.append(None)             # reserve the number before the children
        slot = len(self.functions) - 1
        if isinstance(node, PlainTable):
            bits = bits_per_action(node.n_symbols)
            if bits > MAX_FIELD_BITS:
                raise ValueError(f"a table of {node.n_symbols} symbols needs {bits}-bit fields; "
                                 f"the reader takes at most {MAX_FIELD_BITS}")
            if bits == 0:
                body = "    (void)i;\n    return 0u;   /* one symbol: no bits (Eq. 3.18, N_c = 1) */"
            else:
                body = (f"    return {self.prefix}_field(({self.pos_type}){self.offset}u + "
                        f"({self.pos_type})i * {bits}u, {bits}u);")
            doc = f"plain table of {node.values.size} entries, {bits} bit each, from bit {self.offset}"
            self.offset += node.values.size * bits
        elif isinstance(node, QuantisedTable):
            omega = self.emit(node.omega)
            codebook = self.emit(node.codebook)
            nu, eps = _index_terms(node.blocking, "i")
            n_eps = node.blocking.n_elements
            body = (f"    uint32_t nu = {nu};\n    uint32_t eps = {eps};\n"
                    f"    return {codebook}({omega}(nu) * {n_eps}u + eps);")
            doc = (f"c[omega[nu(i)], eps(i)]: blocking {node.blocking.shape} by "
                   f"{node.blocking.widths}, N_c = {node.n_codewords}")
        elif isinstance(node, PartitionedMap):
            part = node.partition
            after = int(np.prod(part.shape[part.axis + 1:]))
            length = part.shape[part.axis]
            subs = [self.emit(s) for s in node.submaps]
            coord = f"(i / {after}u) % {length}u" if after > 1 else f"i % {length}u"
            lines = [f"    uint32_t lead = i / {after * length}u;",
                     f"    uint32_t c = {coord};", f"    uint32_t rest = i % {after}u;"]
            bounds = part.bounds
            for j, sub in enumerate(subs):
                lo, hi = int(bounds[j]), int(bounds[j + 1])
                local = f"(lead * {hi - lo}u + (c - {lo}u)) * {after}u + rest"
                test = f"if (c < {hi}u) " if j < len(subs) - 1 else ""
                lines.append(f"    {test}return {sub}({local});")
            body = "\n".join(lines)
            doc = (f"pi_kappa(i)(iota(i)): {part.n_parts} slabs of axis {part.axis} of "
                   f"{part.shape}")
        elif isinstance(node, KDTreeMap):
            body, doc = self._kdtree(node, name)
            self.offset += node.size_bits
        else:
            raise TypeError(f"cannot export a {type(node).__name__}")
        self.functions[slot] = (f"/* {doc} */\nstatic uint32_t {name}(uint32_t i)\n{{\n"
                                f"{body}\n}}\n")
        return name


    def _kdtree(self, node: KDTreeMap, name: str):
        """Descend the records from node 0 (``kdtree``): axis, cut, far and near fields."""
        ab, tb, w, M = node.axis_bits, node.cut_bits, node.field_bits, node.n_actions
        if max(ab, tb, w) > MAX_FIELD_BITS:
            raise ValueError(f"a k-d tree field of {max(ab, tb, w)} bits; the reader takes at "
                             f"most {MAX_FIELD_BITS}")
        shape = node.shape
        st = strides(shape)
        T, f = self.pos_type, f"{self.prefix}_field"
        coords = []
        for k, (stride, n) in enumerate(zip(st, shape)):
            c = f"i / {stride}u" if stride > 1 else "i"
            if stride * n < node.n_states:
                c = f"({c}) % {n}u"
            coords.append(c)
        if ab:
            pick = "\n".join(f"        {'if' if k == 0 else 'else if'} (ax == {k}u) c = {cc};"
                               for k, cc in enumerate(coords[:-1]))
            pick = (f"        uint32_t ax = {f}(pos, {ab}u);\n{pick}\n"
                    f"        else c = {coords[-1]};")
        else:
            pick = f"        c = {coords[0]};"
        body = (f"    uint32_t node = 0u;\n    for (;;) {{\n"
                f"        {T} pos = ({T}){self.offset}u + ({T})node * {node.record_bits}u;\n"
                f"        uint32_t c, t, v;\n{pick}\n"
                f"        t = {f}(pos + {ab}u, {tb}u);\n"
                f"        v = {f}(pos + {ab + tb}u + (c >= t ? 0u : {w}u), {w}u);\n"
                f"        if (v < {M}u) return v;\n        node = v - {M}u;\n    }}")
        doc = (f"k-d tree of {node.n_nodes} records ({ab} + {tb} + 2 x {w} bit) over "
               f"{shape}, from bit {self.offset}; far side (index >= cut) first")
        return body, doc


def _c_array(name: str, ctype: str, values, per_line: int = 12) -> str:
    items = [str(v) for v in values]
    rows = [", ".join(items[k:k + per_line]) for k in range(0, len(items), per_line)]
    return f"static const {ctype} {name}[{len(items)}] = {{\n    " + ",\n    ".join(rows) + "\n};\n"


def _quantiser_code(q: Quantiser, prefix: str) -> str:
    """The body of <prefix>_state_index: one block per axis, then the mirror and the index."""
    lines = ["    int32_t k[%d];" % q.grid.ndim, "    double u;", "    int32_t cell;",
             "    if (mirrored) *mirrored = 0;"]
    tables, edge_tables = [], {}          # one table for axes of the same edges (x1 and x2)
    for a, (axis, end) in enumerate(zip(q.grid.axes, q.ends)):
        low, high, n = axis.low, axis.high, axis.size
        lines.append(f"    /* {axis.name}: {n} cells on [{low:g}, {high:g}]"
                     f"{', periodic' if axis.periodic else ''}"
                     f"{'' if axis.is_uniform else ', uneven'} */")
        lines.append(f"    u = (double)x[{q.inputs[a]}];")
        if axis.periodic:   # low + numpy's mod(u - low, span): the result takes span's sign
            span = high - low
            lines += [f"    u = fmod({_minus('u', low)}, {_hex(span)});",
                      f"    if (u < 0.0) u += {_hex(span)};",
                      "    if (u == 0.0) u = 0.0;   /* numpy's mod gives +0 */",
                      f"    u = {_hex(low)} + u;"]
        # the ends first: a double outside int32_t's range must not be converted
        lines += ["    if (u != u) return -1;   /* NaN (and an infinite angle): outside */",
                  f"    if (u < {_hex(low)}) cell = -1;",
                  f"    else if (u >= {_hex(high)}) cell = {n};"]
        if not q.searched(axis):
            scale = axis.size / (high - low)
            lines.append(f"    else cell = (int32_t)floor(({_minus('u', low)}) * {_hex(scale)});")
        else:
            key = tuple(axis.edges.tolist())
            if key not in edge_tables:
                edge_tables[key] = f"{prefix}_edges{a}"
                tables.append(_c_array(edge_tables[key], "double",
                                       [_hex(e) for e in axis.edges], 4))
            edges = edge_tables[key]
            lines += ["    else {   /* searchsorted(edges, u, 'right') - 1 */",
                      f"        int32_t lo = 0, hi = {axis.edges.size};",
                      "        while (lo < hi) {",
                      "            int32_t mid = (lo + hi) / 2;",
                      f"            if ({edges}[mid] <= u) lo = mid + 1; else hi = mid;",
                      "        }", "        cell = lo - 1;", "    }"]
        if axis.periodic or end == CLIP:
            lines.append(f"    if (cell < 0) cell = 0; else if (cell > {n - 1}) cell = {n - 1};")
        else:
            if end == CLOSED:
                lines.append(f"    if (u == {_hex(high)}) cell = {n - 1};")
            lines.append(f"    if (cell < 0 || cell > {n - 1}) return -1;")
        lines.append(f"    k[{a}] = cell;")
    shape = q.grid.shape
    if q.mirror_actions is not None:
        lines.append(f"    if (k[0] >= {shape[0] // 2}) {{   /* the mirror cell (Sec. 5.3.1) */")
        lines += [f"        k[{a}] = {n - 1} - k[{a}];" for a, n in enumerate(shape)]
        lines += ["        if (mirrored) *mirrored = 1;", "    }"]
    expr = "k[0]"
    for a, n in enumerate(q.stored_shape[1:], start=1):
        expr = f"({expr}) * {n} + k[{a}]"
    lines.append(f"    return {expr};")
    return "".join(tables), "\n".join(lines)


@dataclass(frozen=True)
class Export:
    header: Path
    source: Path
    prefix: str
    size_bits: int
    data_bytes: int             # the packed map: ceil(size_bits / 8)
    table_bytes: int            # the quantiser's edges tables and the mirror's action table
    n_states: int
    n_actions: int
    limit_bits: int | None = None   # the robot's memory for the map, when the task has one


def export_c(samap, quantiser: Quantiser, out_dir, prefix: str = "vqmap",
             description: str = "", action_names=None, limit_bits: int | None = None) -> Export:
    """Write ``<prefix>.h`` and ``<prefix>.c`` for a map and its observation grid. A map of
    more than ``limit_bits`` (Eq. 3.18's size, the memory limit of Sec. 6.5.1) is refused
    before anything is written."""
    if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", prefix):
        raise ValueError(f"prefix {prefix!r} is not a C identifier")
    if limit_bits is not None and int(samap.size_bits) > limit_bits:
        raise ValueError(f"the map has {int(samap.size_bits):,} bit "
                         f"({-(-int(samap.size_bits) // 8):,} bytes), over the limit of "
                         f"{limit_bits:,} bit ({limit_bits // 8:,} bytes)")
    node = as_table(samap)
    n_states = int(node.n_states) if isinstance(node, PartitionedMap) else int(np.prod(node.shape))
    if n_states != quantiser.n_states:
        raise ValueError(f"the map has {n_states} states, the quantiser's grid stores "
                         f"{quantiser.n_states}")
    if n_states >= 2 ** 31:
        raise ValueError(f"{n_states} states do not fit the int32_t state index")
    n_actions = n_actions_of(samap)
    bits = map_bits(samap)
    size_bits = int(samap.size_bits)
    if bits.size != size_bits:
        raise AssertionError(f"{bits.size} bits written for a map of {size_bits}")
    data = np.packbits(bits)
    pos_type = "uint32_t" if size_bits < 2 ** 32 else "uint64_t"
    writer = _Writer(prefix, pos_type)
    root = writer.emit(node)
    tables, quantise = _quantiser_code(quantiser, prefix)
    mirror = ""
    searched = {tuple(a.edges.tolist()) for a in quantiser.grid.axes if quantiser.searched(a)}
    table_bytes = 8 * sum(len(e) for e in searched)     # the distinct edges tables
    if quantiser.mirror_actions is not None:
        mirror = _c_array(f"{prefix}_mirror_action", "uint8_t", quantiser.mirror_actions)
        table_bytes += len(quantiser.mirror_actions)
    P = prefix.upper()
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    axes = ", ".join(f"{a.name} ({a.size})" for a in quantiser.observed_axes)
    order = ""
    if quantiser.inputs != tuple(range(quantiser.grid.ndim)):
        order = (f" * state index: over {', '.join(quantiser.grid.names)}, the last "
                 f"fastest.\n")
    description = description.replace("\n", "\n * ")
    names = ""
    if action_names is not None:
        names = "".join(f" *   {k}: {nm}\n" for k, nm in enumerate(action_names))
        names = " * actions:\n" + names
    header = (
        f"/* {prefix}.h -- a state-action map exported by vqmdp. {description}\n"
        f" * {n_states} states, {n_actions} actions, {size_bits} bit of data"
        f"{'' if limit_bits is None else f' (the limit: {limit_bits} bit)'}.\n"
        f" * observation x[]: {axes}, in this order.\n{order}{names} */\n"
        f"#ifndef {P}_H\n#define {P}_H\n\n#include <stdint.h>\n\n"
        f"#define {P}_N_STATES {n_states}u\n#define {P}_N_ACTIONS {n_actions}\n"
        f"#define {P}_N_DIMS {quantiser.grid.ndim}\n#define {P}_SIZE_BITS {size_bits}u\n"
        f"#define {P}_DATA_BYTES {data.size}u\n\n"
        f"/* the action of a stored state, -1 for an index outside the map */\n"
        f"int {prefix}_action(uint32_t state_index);\n"
        f"/* the stored state holding observation x, -1 outside the grid; *mirrored (when not\n"
        f"   NULL) is set to 1 when the map is read on the mirror side, else 0 */\n"
        f"int32_t {prefix}_state_index(const float *x, int *mirrored);\n"
        f"/* the action to take at observation x, -1 outside the grid */\n"
        f"int {prefix}_decide(const float *x);\n\n#endif\n")
    field_reader = ""
    if data.size:
        field_reader = (
            _c_array(f"{prefix}_data", "uint8_t", data.tolist(), 16)
            + f"\n/* the width-bit field at bit position bit, most significant bit first */\n"
            f"static uint32_t {prefix}_field({pos_type} bit, uint32_t width)\n{{\n"
            f"    {pos_type} byte = bit >> 3;\n"
            f"    uint32_t need = (uint32_t)(bit & 7u) + width;\n"
            f"    uint32_t window = 0u, got = 0u;\n"
            f"    while (got < need) {{\n"
            f"        window = (window << 8) | {prefix}_data[byte++];\n"
            f"        got += 8u;\n    }}\n"
            f"    return (window >> (got - need)) & ((1u << width) - 1u);\n}}\n")
    decide = (f"    int mirrored = 0;\n    int32_t s = {prefix}_state_index(x, &mirrored);\n"
              f"    int a;\n    if (s < 0) return -1;\n    a = {prefix}_action((uint32_t)s);\n")
    decide += (f"    return mirrored ? {prefix}_mirror_action[a] : a;\n"
               if quantiser.mirror_actions is not None else "    (void)mirrored;\n    return a;\n")
    source = (
        f"/* {prefix}.c -- generated by vqmdp.export; the map's data is {data.size} bytes. */\n"
        f'#include <math.h>\n#include <stdint.h>\n#include <stddef.h>\n#include "{prefix}.h"\n\n'
        f"{field_reader}\n" + "\n".join(reversed(writer.functions)) + "\n"
        f"int {prefix}_action(uint32_t state_index)\n{{\n"
        f"    if (state_index >= {P}_N_STATES) return -1;\n"
        f"    return (int){root}(state_index);\n}}\n\n{tables}{mirror}\n"
        f"int32_t {prefix}_state_index(const float *x, int *mirrored)\n{{\n"
        f"{quantise}\n}}\n\n"
        f"int {prefix}_decide(const float *x)\n{{\n{decide}}}\n")
    (out_dir / f"{prefix}.h").write_text(header)
    (out_dir / f"{prefix}.c").write_text(source)
    return Export(out_dir / f"{prefix}.h", out_dir / f"{prefix}.c", prefix, size_bits,
                  int(data.size), int(table_bytes), n_states, n_actions, limit_bits)


def object_sizes(source, compiler: str = "gcc", flags=("-std=c99", "-Os")) -> dict | None:
    """Section sizes (bytes) of the compiled source: code (.text) and read-only data
    (.rodata: the map and the quantiser's tables), by ``size -A``; None without the tools."""
    if shutil.which(compiler) is None or shutil.which("size") is None:
        return None
    source = Path(source)
    with tempfile.TemporaryDirectory() as tmp:
        obj = Path(tmp) / "map.o"
        subprocess.run([compiler, *flags, "-c", str(source), "-I", str(source.parent), "-o",
                        str(obj)], check=True, capture_output=True, text=True)
        out = subprocess.run(["size", "-A", str(obj)], check=True, capture_output=True,
                             text=True).stdout
    sections = {}
    for line in out.splitlines():
        parts = line.split()
        if len(parts) >= 2 and parts[0].startswith(".") and parts[1].isdigit():
            sections[parts[0]] = int(parts[1])
    return {"code_bytes": sum(v for k, v in sections.items() if k.startswith(".text")),
            "rodata_bytes": sum(v for k, v in sections.items() if k.startswith(".rodata"))}


# ----------------------------------------------------------------------------- checking the C
# the compilers a check builds with: gcc as a robot's toolchain would, tcc as a second,
# unrelated front end; a warning fails the check as an error does
COMPILERS = {"gcc": ("gcc", "-std=c99", "-O2", "-Wall", "-Wextra", "-pedantic"),
             "tcc": ("tcc", "-Wall")}

# a driver reading binary rows on stdin: "states" uint32 indices -> int32 actions; "range lo
# hi" -> the int32 actions of lo..hi-1 (no input); "points" float rows -> int32 (state index,
# mirrored, decided action) per row
PROBE = r"""
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "{p}.h"
#define CHUNK 4096
int main(int argc, char **argv)
{{
    static uint32_t s[CHUNK];
    static int32_t out[3 * CHUNK];
    static float x[CHUNK * {P}_N_DIMS];
    size_t n, k;
    if (argc == 2 && strcmp(argv[1], "states") == 0) {{
        while ((n = fread(s, sizeof s[0], CHUNK, stdin)) > 0) {{
            for (k = 0; k < n; k++) out[k] = (int32_t){p}_action(s[k]);
            if (fwrite(out, sizeof out[0], n, stdout) != n) return 1;
        }}
        return 0;
    }}
    if (argc == 4 && strcmp(argv[1], "range") == 0) {{
        uint32_t i = (uint32_t)strtoul(argv[2], NULL, 10), hi = (uint32_t)strtoul(argv[3], NULL, 10);
        while (i < hi) {{
            for (n = 0; n < CHUNK && i < hi; n++, i++) out[n] = (int32_t){p}_action(i);
            if (fwrite(out, sizeof out[0], n, stdout) != n) return 1;
        }}
        return 0;
    }}
    if (argc == 2 && strcmp(argv[1], "points") == 0) {{
        while ((n = fread(x, sizeof x[0] * {P}_N_DIMS, CHUNK, stdin)) > 0) {{
            for (k = 0; k < n; k++) {{
                int mirrored = 0;
                out[3 * k] = {p}_state_index(&x[k * {P}_N_DIMS], &mirrored);
                out[3 * k + 1] = mirrored;
                out[3 * k + 2] = {p}_decide(&x[k * {P}_N_DIMS]);
            }}
            if (fwrite(out, sizeof out[0], 3 * n, stdout) != 3 * n) return 1;
        }}
        return 0;
    }}
    fprintf(stderr, "usage: %s states | range LO HI | points\n", argv[0]);
    return 2;
}}
"""


class CompileError(RuntimeError):
    """The exported C did not compile cleanly (an error or a warning)."""


@dataclass(frozen=True)
class Probe:
    """An exported map compiled with its driver (``PROBE``): runs the C on arrays."""

    binary: Path
    compiler: str

    def _run(self, args, data: bytes = b"") -> bytes:
        return subprocess.run([str(self.binary), *args], input=data, capture_output=True,
                              check=True).stdout

    def actions(self, states) -> np.ndarray:
        """<prefix>_action of each uint32 state index."""
        states = np.ascontiguousarray(states, dtype=np.uint32)
        return np.frombuffer(self._run(["states"], states.tobytes()), dtype=np.int32)

    def action_range(self, low: int, high: int) -> np.ndarray:
        """<prefix>_action of the indices low .. high - 1."""
        return np.frombuffer(self._run(["range", str(int(low)), str(int(high))]),
                             dtype=np.int32)

    def points(self, points) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(state index, mirrored, decided action) of float observations, one per row."""
        points = np.ascontiguousarray(points, dtype=np.float32)
        out = np.frombuffer(self._run(["points"], points.tobytes()), dtype=np.int32)
        out = out.reshape(-1, 3)
        return out[:, 0].astype(np.int64), out[:, 1].astype(bool), out[:, 2].astype(np.int64)


def build_probe(source, prefix: str, compiler, work_dir) -> Probe:
    """Compile ``source`` (with its header beside it) and the driver into ``work_dir``;
    ``compiler`` is a name of ``COMPILERS`` or a command line. CompileError on an error or
    any warning."""
    command = list(COMPILERS[compiler] if isinstance(compiler, str) else compiler)
    source, work_dir = Path(source), Path(work_dir)
    work_dir.mkdir(parents=True, exist_ok=True)
    driver = work_dir / f"{prefix}_probe.c"
    driver.write_text(PROBE.format(p=prefix, P=prefix.upper()))
    binary = work_dir / f"{prefix}_probe_{Path(command[0]).name}"
    done = subprocess.run([*command, "-I", str(source.parent), str(driver), str(source), "-o",
                           str(binary), "-lm"], capture_output=True, text=True)
    if done.returncode != 0 or done.stderr.strip():
        raise CompileError(f"{' '.join(command)} on {source}: exit {done.returncode}\n"
                           f"{done.stderr.strip()}")
    return Probe(binary, Path(command[0]).name)


def random_observations(quantiser: Quantiser, n: int, seed: int = 0) -> np.ndarray:
    """(n, ndim) float32 observations, in the observation's order: each coordinate uniform
    over its axis and 10 % beyond (several turns on a periodic axis), every edge of every
    axis itself among them."""
    rng = np.random.default_rng(seed)
    cols = []
    for axis in quantiser.observed_axes:
        span = axis.high - axis.low
        margin = 2 * span if axis.periodic else 0.1 * span
        c = rng.uniform(axis.low - margin, axis.high + margin, n)
        c[: axis.edges.size] = axis.edges[:n]
        cols.append(rng.permutation(c))
    return np.stack(cols, axis=1).astype(np.float32)


def _first_differences(got, want, where, limit: int = 5) -> list:
    bad = np.flatnonzero(np.asarray(got) != np.asarray(want))[:limit]
    return [{"at": int(where[k]), "c": int(got[k]), "python": int(want[k])} for k in bad]


def check_c(source, prefix: str, lookup, quantiser: Quantiser, *, states="all",
            points=None, simulator_index=None, compilers=("gcc", "tcc"), work_dir=None,
            chunk: int = 1 << 22) -> dict:
    """The exported C against Python, under each compiler: ``<prefix>_action`` of ``states``
    ("all" or an array of indices) against ``lookup(states)`` (the map as Python reads it,
    chunk by chunk, once for all compilers), and of the index past the map (-1); for float
    ``points`` (rows in the observation's order) ``<prefix>_state_index`` and the mirror flag
    against ``Quantiser.index`` and, when given, the index ``simulator_index(points)`` (a
    task's own lookup, -1 outside), and ``<prefix>_decide`` against ``lookup`` at Python's
    index (the action mirrored back, -1 outside). A compiler that is not installed is
    reported ``missing``. Returns {compiler: counts, mismatches and their first few cases}."""
    every = isinstance(states, str)
    if every and states != "all":
        raise ValueError(f"states must be 'all' or an array of indices, got {states!r}")
    n_states = quantiser.n_states
    total = n_states if every else len(states)
    report, probes = {}, {}
    with tempfile.TemporaryDirectory() as tmp:
        for cc in compilers:
            command = COMPILERS[cc] if isinstance(cc, str) else tuple(cc)
            name = Path(command[0]).name
            if shutil.which(command[0]) is None:
                report[name] = {"missing": True}
                continue
            t0 = time.perf_counter()
            probes[name] = build_probe(source, prefix, command, Path(work_dir or tmp) / name)
            report[name] = {"missing": False, "compile_seconds": round(time.perf_counter() - t0, 2),
                            "states": 0, "action_mismatches": 0, "first_action_mismatches": [],
                            "check_seconds": 0.0}
        python_s = 0.0
        for lo in range(0, total, chunk):
            hi = min(total, lo + chunk)
            idx = np.arange(lo, hi, dtype=np.int64) if every else \
                np.asarray(states[lo:hi], dtype=np.int64)
            t0 = time.perf_counter()
            want = np.asarray(lookup(idx), dtype=np.int64)
            python_s += time.perf_counter() - t0
            for name, probe in probes.items():
                r, t0 = report[name], time.perf_counter()
                got = probe.action_range(lo, hi) if every else probe.actions(idx)
                bad = got != want
                r["states"] += int(idx.size)
                r["action_mismatches"] += int(bad.sum())
                if bad.any() and len(r["first_action_mismatches"]) < 5:
                    r["first_action_mismatches"] += _first_differences(got, want, idx)
                r["check_seconds"] += time.perf_counter() - t0
        if points is not None:
            pts = np.ascontiguousarray(points, dtype=np.float32)
            index, mirror = quantiser.index(pts.astype(np.float64))
            inside = index >= 0
            decide = np.full(index.shape, -1, dtype=np.int64)
            if inside.any():
                a = np.asarray(lookup(index[inside]), dtype=np.int64)
                if quantiser.mirror_actions is not None:
                    a = np.where(mirror[inside], np.asarray(quantiser.mirror_actions)[a], a)
                decide[inside] = a
            sim = None if simulator_index is None else \
                np.asarray(simulator_index(pts.astype(np.float64)), dtype=np.int64)
            rows = np.arange(len(pts))
        for name, probe in probes.items():
            r, t0 = report[name], time.perf_counter()
            r["past_the_end"] = int(probe.actions([n_states])[0])
            if points is not None:
                s, mirrored, decided = probe.points(pts)
                r.update({"points": len(pts), "points_inside": int(inside.sum()),
                          "index_mismatches": int((s != index).sum())
                          + int((mirrored != mirror).sum()),
                          "decide_mismatches": int((decided != decide).sum()),
                          "first_index_mismatches": _first_differences(s, index, rows),
                          "first_decide_mismatches": _first_differences(decided, decide, rows)})
                if sim is not None:
                    r["simulator_index_mismatches"] = int((s != sim).sum())
                    r["first_simulator_index_mismatches"] = _first_differences(s, sim, rows)
            r["check_seconds"] = round(r["check_seconds"] + time.perf_counter() - t0, 2)
            r["python_seconds"] = round(python_s, 2)
            r["ok"] = (r["action_mismatches"] == 0 and r["past_the_end"] == -1
                       and r.get("index_mismatches", 0) == 0
                       and r.get("decide_mismatches", 0) == 0
                       and r.get("simulator_index_mismatches", 0) == 0)
    return report
