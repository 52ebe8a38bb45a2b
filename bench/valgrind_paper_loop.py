"""The paper loop in a C host under valgrind (memcheck): invalid accesses in the FMU binary.

    python bench/valgrind_paper_loop.py [--stop-time 0.05] [--step 1e-4] [--keep DIR]

Builds the FMUs if stale, extracts the plant, the reference and the proposed controller, compiles
tests/c_host/fmi2_host.c and runs `fmi2_host --loop` on them (the host loads each binary, which starts
the recorded Python itself; plain environment: HOME and PATH=/usr/bin:/bin only) under
`valgrind --tool=memcheck`, through to the process exit. Counts, from valgrind's XML report, the invalid
reads and writes (and every other error) whose faulting instruction is in an FMU binary, and those with
an FMU binary anywhere in their stack. The last line is one JSON object. Exit code 1 when the faulting
instruction of an invalid read or write is in an FMU binary.
"""

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET
import zipfile
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from cosim import build  # noqa: E402

LOOP = ("RobotArmPlant", "ReferenceTrajectory", "ProposedANFTSMC")


def compile_host(out):
    import fmpy
    cc = shutil.which("cc") or shutil.which("gcc")
    if cc is None:
        raise SystemExit("no C compiler (cc/gcc)")
    headers = Path(fmpy.__file__).parent / "c-code"
    subprocess.run([cc, "-O1", "-g", f"-I{headers}", "-o", str(out), str(ROOT / "tests" / "c_host" / "fmi2_host.c"),
                    "-ldl", "-lm"], check=True)
    return out


def errors_of(xml_path):
    """(kind, [object file of each frame, innermost first]) of every error in valgrind's XML."""
    out = []
    for err in ET.parse(xml_path).getroot().iter("error"):
        kind = err.findtext("kind")
        stack = err.find("stack")
        objs = [f.findtext("obj") or "" for f in stack.iter("frame")] if stack is not None else []
        out.append((kind, objs))
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--stop-time", type=float, default=0.05)
    ap.add_argument("--step", type=float, default=1e-4)
    ap.add_argument("--keep", help="keep the extracted FMUs, host and valgrind report in this folder")
    args = ap.parse_args(argv)
    if shutil.which("valgrind") is None:
        raise SystemExit("valgrind is not installed (apt-get install valgrind)")
    fmus = {p.stem: p for p in build.build(LOOP, quiet=True)}
    work = Path(args.keep) if args.keep else Path(tempfile.mkdtemp(prefix="valgrind_loop_"))
    work.mkdir(parents=True, exist_ok=True)
    try:
        dirs = []
        for name in LOOP:
            d = work / name
            with zipfile.ZipFile(fmus[name]) as z:
                z.extractall(d)
            dirs.append(str(d))
        host = compile_host(work / "fmi2_host")
        report = work / "memcheck.xml"
        cmd = ["valgrind", "--tool=memcheck", f"--xml=yes", f"--xml-file={report}", "--error-limit=no",
               "--num-callers=40", str(host), "--loop", repr(args.stop_time), repr(args.step)] + dirs
        env = {"HOME": os.environ.get("HOME", "/root"), "PATH": "/usr/bin:/bin"}
        print("$ " + " ".join(cmd), flush=True)
        r = subprocess.run(cmd, env=env, capture_output=True, text=True)
        print(r.stdout, end="")
        if r.returncode != 0:
            print(r.stderr[-4000:], file=sys.stderr)
            raise SystemExit(f"the host failed under valgrind (exit {r.returncode})")
        binaries = tuple(f"/binaries/linux64/{n}.so" for n in LOOP)
        in_fmu = lambda obj: obj.endswith(binaries)  # noqa: E731
        errors = errors_of(report)
        innermost = Counter(kind for kind, objs in errors if objs and in_fmu(objs[0]))
        anywhere = Counter(kind for kind, objs in errors if any(in_fmu(o) for o in objs))
        invalid = ("InvalidRead", "InvalidWrite")
        n_invalid = sum(innermost[k] for k in invalid)
        n_invalid_stack = sum(anywhere[k] for k in invalid)
        print(f"valgrind errors in the whole process: {len(errors)} ({dict(Counter(k for k, _ in errors))})")
        print(f"invalid reads/writes whose faulting instruction is in an FMU binary: {n_invalid}")
        print(f"invalid reads/writes with an FMU binary anywhere in the stack: {n_invalid_stack}")
        print(f"any error whose faulting instruction is in an FMU binary: {sum(innermost.values())} "
              f"({dict(innermost)})")
        print(json.dumps({"errors_total": len(errors), "invalid_in_fmu_binary": n_invalid,
                          "invalid_with_fmu_binary_in_stack": n_invalid_stack,
                          "errors_in_fmu_binary": dict(innermost), "errors_with_fmu_binary_in_stack": dict(anywhere)}))
        return 1 if n_invalid else 0
    finally:
        if not args.keep:
            shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
