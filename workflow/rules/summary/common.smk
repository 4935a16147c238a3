# Across tasks (thesis ch. 7, Sec. 7.1-7.2): Tables 7.1-7.4 and 7.7 from what the tasks made.
# A task in the default run (the puddle world; the others when their in_all is set) is an
# input and gets made; a task made on demand is read when its results exist and its rows are
# marked missing otherwise. Which of those files exist is a parameter, so a task finished
# later makes the tables again. Made by `snakemake summary`, not by the default run.
import os

SUMMARY_DIR = "results/summary"
from vqmdp.experiments.summary import SUMMARY_TABLES
SUMMARY_TARGETS = [f"{SUMMARY_DIR}/{t}.csv" for t in SUMMARY_TABLES]
SUMMARY_SECTIONS = {"table7_1": "7.1.1 Performance of VQ maps", "table7_2": "7.1.1 Performance of VQ maps",
                    "table7_3": "7.1.2 Computing complexity", "table7_4": "7.1.2 Computing complexity",
                    "table7_7": "7.2 State-value distortion"}


def _summary_sources():
    """(sources for vqmdp.experiments.summary, files made by the default run)."""
    required, sources = [], {"rows": {}, "benchmarks": {}, "comparisons": {}}
    rows, bench, comp = sources["rows"], sources["benchmarks"], sources["comparisons"]
    n_max = max(PUDDLE_N)
    rows["puddle"] = {"vi": {str(n): map_store(n, "vi.zarr") for n in PUDDLE_N}}
    bench["puddle"] = {"what": f"N = {n_max}^2: transitions, value iteration",
                       "files": [benchfile(f"puddle/n~{n_max}/{s}")
                                 for s in ("transitions", "value_iteration")]}
    required += rows["puddle"]["vi"].values()
    if VQ:
        rows["puddle"]["table3_1"] = f"{PUDDLE_DIR}/table3_1.csv"
        comp["puddle"] = f"{PUDDLE_DIR}/fig7_1.csv"
        required += [rows["puddle"]["table3_1"], comp["puddle"]]
        if LAYERED:     # Table 7.1's puddle rows are Table 4.3's (tuned DLVQ maps)
            rows["puddle"]["table4_3"] = f"{PUDDLE_DIR}/table4_3.csv"
            required.append(rows["puddle"]["table4_3"])
        # each step on the largest map it runs on: PNN + Lloyd on every VQ map, VQ value
        # iteration and DLVQ on those of puddle.vq.vqvi.maps
        n_vq = max(VQ["maps"])
        steps, algorithms = [(n_vq, "distortion"), (n_vq, "cluster")], ["PNN", "Lloyd"]
        if VQVI:
            n_vi = max(VQVI["maps"])
            steps.append((n_vi, "vq_value_iteration"))
            algorithms.append("VI")
            if LAYERED:
                steps.append((n_vi, "dlvq"))
                algorithms.append("DLVQ")
        bench["puddle"] = {**bench["puddle"],
                           "vq_what": "horizontal, state value: " + ", ".join(
                               f"{s} at N = {n}^2" for n, s in steps),
                           "vq_files": [benchfile(horizontal_state_value(n, s)) for n, s in steps],
                           "algorithms": ", ".join(algorithms)}
    measure = "state_value"
    acro_map = ACROBOT["vq"]["map"] if ACROBOT else "normal"
    acrobot = {"vi": acrobot_map(acro_map, "vi.zarr"), "table5_6": f"{ACROBOT_DIR}/table5_6.csv"}
    rows["acrobot"] = acrobot
    comp["acrobot"] = f"{ACROBOT_DIR}/table7_5.csv"
    bench["acrobot"] = {"what": f"map {acro_map}: transitions, value iteration",
                        "files": [benchfile(f"acrobot/map~{acro_map}/{s}")
                                  for s in ("transitions", "value_iteration")],
                        "vq_files": [benchfile(acrobot_vq("compress", measure))],
                        "algorithms": "Lloyd (doubling starts), state value"}
    if ACROBOT and ACROBOT["in_all"]:
        required += [acrobot["vi"], acrobot["table5_6"], comp["acrobot"]]
    rows["ball"] = {"vi": f"{BALL_DIR}/vi.zarr", "chosen": f"{BALL_DIR}/chosen.json",
                    "n_parts": BALL["vq"]["n_parts"] if BALL else 3}
    bench["ball"] = {"what": "tables, value iteration",
                     "files": [benchfile("ball/tables"), benchfile("ball/value_iteration")],
                     "vq_files": [benchfile(ball_blocking_store(b, "compress"))
                                  for b in (BALL_BLOCKINGS if BALL else [])],
                     "algorithms": "PNN with partitioning, one job per blocking"}
    if BALL and BALL["in_all"]:
        required += [rows["ball"]["vi"], rows["ball"]["chosen"]]
    start = SCORING["vq8"]["start"] if SCORING else "split"
    rows["scoring"] = {"vq8_map": f"{SCORING_DIR}/vq8_map.json", "vi8": f"{SCORING_DIR}/vi8.json"}
    comp["scoring"] = f"{SCORING_DIR}/table7_6.csv"
    bench["scoring"] = {"what": "tables, 8-D value iteration",
                        "files": [benchfile("scoring/tables"),
                                  benchfile("scoring/value_iteration_8d")],
                        "vq_files": [benchfile(f"scoring/vq8_state_value_{start}")],
                        "algorithms": f"Lloyd ({start} start), state value"}
    return sources, sorted(set(required))


SUMMARY_SOURCES, SUMMARY_REQUIRED = _summary_sources()


def _listed(obj):
    if isinstance(obj, dict):
        return [p for v in obj.values() for p in _listed(v)]
    if isinstance(obj, list):
        return [p for v in obj for p in _listed(v)]
    return [obj] if isinstance(obj, str) and obj.startswith("results/") else []


# the optional files that exist now: a change reruns the tables
SUMMARY_PRESENT = sorted(p for p in set(_listed(SUMMARY_SOURCES)) - set(SUMMARY_REQUIRED)
                         if os.path.exists(p))
