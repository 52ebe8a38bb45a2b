"""Instructions per step of the paper loop, counted by valgrind's callgrind: master vs floor vs direct.

    python bench/loop_instructions.py [--steps 5000] [--fmu-dir DIR]

Wall-clock ratios (bench/cosim_bench.py) move by a few percent with the machine's load and clock; an
instruction count does not (the same binary, inputs and environment give the same count, whatever else
the machine runs). Each path of cosim_bench.py runs in its own process under callgrind twice, for 1000
and 1000 + --steps steps; the difference divided by --steps is its cost per step without the set-up:
  master:  fmikit.master, recording every 10 steps (bench/cosim_bench.py's (a));
  floor:   bare ctypes FMI calls on the same FMUs ((c));
  direct:  the model core without FMI ((b)).
Prints a table and, last, one JSON object. Takes a few minutes (callgrind runs Python ~50x slower).
"""
import argparse
import json
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

_RUN = r"""
import sys
sys.path.insert(0, {bench!r})
import cosim_bench as cb
mode, steps, fmu_dir = sys.argv[1], int(sys.argv[2]), sys.argv[3] or None
if mode == "direct":
    adv, close, _ = cb.direct_runner(1e-5, 1.0)
else:
    fmus = cb.fmu_paths(fmu_dir)
    adv, close, _ = (cb.floor_runner if mode == "floor" else cb.master_runner)(fmus, 1e-5, 1.0)
adv(steps)
close()
"""


def count(mode, steps, fmu_dir, tmp):
    out = Path(tmp) / f"{mode}.{steps}.callgrind"
    script = Path(tmp) / "run.py"
    script.write_text(_RUN.format(bench=str(ROOT / "bench")))
    r = subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}", sys.executable,
                        str(script), mode, str(steps), fmu_dir or ""], capture_output=True, text=True, cwd=str(ROOT))
    m = re.search(r"Collected\s*:\s*(\d+)", r.stderr)
    if r.returncode != 0 or not m:
        raise SystemExit(f"callgrind run of {mode} ({steps} steps) failed:\n{r.stderr[-2000:]}")
    return int(m.group(1))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=5000, help="steps counted beyond the first 1000")
    ap.add_argument("--fmu-dir", default=None, help="FMUs to use as they are (default: fmus/, rebuilt when stale)")
    args = ap.parse_args(argv)
    if not shutil.which("valgrind"):
        raise SystemExit("valgrind is not installed (apt-get install valgrind)")
    if args.fmu_dir is None:
        sys.path.insert(0, str(ROOT / "bench"))
        import cosim_bench
        cosim_bench.fmu_paths()          # build fmus/ now if stale, not inside a counted run
    per = {}
    with tempfile.TemporaryDirectory(prefix="loop_instr_") as tmp:
        for mode in ("master", "floor", "direct"):
            a = count(mode, 1000, args.fmu_dir, tmp)
            b = count(mode, 1000 + args.steps, args.fmu_dir, tmp)
            per[mode] = (b - a) / args.steps
    print(f"paper loop, h = 1e-05 s: instructions per step (callgrind, {args.steps} steps beyond the first 1000)")
    for mode, v in per.items():
        print(f"{mode:<8}{v:>12.0f}")
    print(f"floor / master = {per['floor'] / per['master']:.4f}   (as steps/s: master vs floor)")
    print(f"direct / master = {per['direct'] / per['master']:.4f}   (as steps/s: master vs direct)")
    print(json.dumps({"instructions_per_step": {k: round(v, 1) for k, v in per.items()},
                      "master_vs_floor": round(per["floor"] / per["master"], 4),
                      "master_vs_direct": round(per["direct"] / per["master"], 4)}))


if __name__ == "__main__":
    main()
