# Puddle world (thesis ch. 2-4): its config sections, default targets and store paths.
import pandas as pd
from snakemake.utils import Paramspace

PUDDLE = config["puddle"]
_TARGETS_BEFORE_PUDDLE = len(ALL_TARGETS)
PUDDLE_N = PUDDLE["n"]
PUDDLE_DIR = "results/puddle"
VQ_DIR = f"{PUDDLE_DIR}/vq"
BASELINES_DIR = f"{PUDDLE_DIR}/baselines"

wildcard_constraints:
    n=r"\d+",
    wx=r"\d+",
    wy=r"\d+",
    distortion=r"[a-z_]+",


def map_store(n, kind):
    """A store of the uncompressed map n: grid.json, mdp.zarr, vi.zarr or evaluation.json."""
    return f"{PUDDLE_DIR}/n~{n}/{kind}"


def puddle_store(kind):
    """One kind of store of every map of puddle.n."""
    return [map_store(n, kind) for n in PUDDLE_N]


def puddle_mem_mb(wildcards):
    """Memory of a job on the n x n map (common.smk "resources"): about 0.9 kB a state over
    the libraries at n = 400 (measured 345 MiB against 205 MiB at n = 20), 2 kB requested."""
    return mem_mb(2000 * int(wildcards.n) ** 2)


def divisors(n):
    return [d for d in range(1, n + 1) if n % d == 0]


def finer_map(n):
    """The next finer puddle map after n (Tables 4.2 and 4.3 pair each map with it)."""
    return min(m for m in PUDDLE_N if m > int(n))


ALL_TARGETS += [f"{PUDDLE_DIR}/{name}" for name in
                ("fig2_9.png", "fig2_10.png", "fig2_11.png", "fig2_12.txt", "fig2_13.csv",
                 "fig2_13.png", "table4_1.csv", "fig4_8.png")]


def vq_grid(cfg):
    """(n, w_x, w_y, distortion) of every VQ store: the configured grid plus Fig. 3.10's."""
    rows = [(n, b[0] or n, b[1] or n, m) for n in cfg["maps"] for b in cfg["blockings"]
            for m in cfg["distortions"]]
    f = cfg["figures"]["fig3_10"]
    rows += [(f["n"], b[0] or f["n"], b[1] or f["n"], "state_value") for b in f["blockings"]]
    rows = sorted(set(rows))
    return pd.DataFrame(rows, columns=["n", "wx", "wy", "distortion"])


VQ = PUDDLE.get("vq")
if VQ:
    VQ_SPACE = Paramspace(vq_grid(VQ))
    ALL_TARGETS += [f"{PUDDLE_DIR}/{name}" for name in
                    ("fig3_10.png", "fig3_11.csv", "fig3_11.png", "table3_1.csv", "fig3_12.png",
                     "fig3_13.png", "fig7_1.csv", "fig7_1.png", "fig7_2.png", "vq_maps.csv")]
VQVI = VQ.get("vqvi") if VQ else None
if VQVI:
    ALL_TARGETS += [f"{PUDDLE_DIR}/{name}" for name in ("fig4_6.csv", "fig4_6.png", "fig4_7.png")]
VALUE_LOSS = VQ.get("value_loss") if VQ else None
if VALUE_LOSS:
    ALL_TARGETS += [f"{PUDDLE_DIR}/{name}" for name in
                    ("fig4_1.png", "fig4_2.png", "fig4_3.png", "fig4_1_3.csv")]
BLOCKING = VQ.get("blocking_study") if VQ else None
if BLOCKING:
    BLOCKING_N = BLOCKING["fig4_11"]["n"]
    if BLOCKING["in_all"]:
        ALL_TARGETS += [f"{PUDDLE_DIR}/{name}" for name in
                        ("fig4_10.csv", "fig4_10.png", "fig4_11.csv", "fig4_11.png")]
LAYERED = VQ.get("layered") if VQ else None
if LAYERED:
    ALL_TARGETS += [f"{PUDDLE_DIR}/{name}" for name in
                    ("fig4_15.csv", "fig4_15.png", "table4_2.csv", "table4_3.csv")]
BASELINES = PUDDLE.get("baselines")
BASELINE_TARGETS = [f"{PUDDLE_DIR}/{name}" for name in
                    ("fig2_15.png", "fig2_17.png", "fig2_18.csv", "fig2_18.png", "fig3_16.png",
                     "fig3_17.csv", "fig3_17.png", "fig3_18.png", "table3_2.csv", "fig4_16.png",
                     "peers.csv", "peers.png", "peers_smallest.csv")]
if BASELINES and BASELINES["in_all"]:
    ALL_TARGETS += BASELINE_TARGETS
PUDDLE_TARGETS = ALL_TARGETS[_TARGETS_BEFORE_PUDDLE:]
if not PUDDLE.get("in_all", True):   # an example config that runs only its own task
    del ALL_TARGETS[_TARGETS_BEFORE_PUDDLE:]


def vq_store(kind, **select):
    """Paths of one kind of VQ output for the grid rows matching ``select``."""
    df = VQ_SPACE.dataframe
    for key, value in select.items():
        df = df[df[key] == value]
    return [f"{VQ_DIR}/{VQ_SPACE.wildcard_pattern.format(**row)}/{kind}" for row in
            df.to_dict("records")]


def vq_store_of(n, wx, wy, distortion, kind):
    """One VQ store by its grid values (wildcards allowed), whether or not in the grid."""
    return f"{VQ_DIR}/n~{n}/wx~{wx}/wy~{wy}/distortion~{distortion}/{kind}"


def horizontal_state_value(n, kind):
    """A store of the state-value, horizontal-blocking VQ maps of map n."""
    return vq_store_of(n, n, 1, "state_value", kind)


def baseline_store(kind, n, suffix):
    """A baseline's store or table of map n: tile/, trees/ or peers/ n~{n}.zarr or .csv."""
    return f"{BASELINES_DIR}/{kind}/n~{n}.{suffix}"
