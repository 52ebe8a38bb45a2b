"""The compiled-binary cache (fmikit.toolchain.cached_binary): processes that ask for the same missing binary
at once make it once (the others wait for it, then read it); a binary already cached is read, not made."""
import os
import subprocess
import sys
import time

ASK = """
import sys, time
from fmikit.toolchain import cached_binary
def make():
    with open(sys.argv[1], "a") as f:
        f.write("made\\n")
    time.sleep(1.5)                 # long enough for the other process to ask meanwhile
    return b"binary bytes"
sys.stdout.write(cached_binary("k" * 64, make).decode())
"""


def _ask_at_once(n, made, env):
    procs = [subprocess.Popen([sys.executable, "-c", ASK, str(made)], env=env, stdout=subprocess.PIPE, text=True)
             for _ in range(n)]
    return [p.communicate(timeout=120)[0] for p in procs], [p.returncode for p in procs]


def test_processes_asking_at_once_make_the_binary_once(tmp_path):
    env = dict(os.environ, FMIKIT_CACHE_DIR=str(tmp_path / "cache"))
    made = tmp_path / "made.txt"
    t0 = time.monotonic()
    outs, codes = _ask_at_once(3, made, env)
    assert codes == [0, 0, 0] and outs == ["binary bytes"] * 3
    assert made.read_text() == "made\n", made.read_text()          # one process made it, two waited
    assert time.monotonic() - t0 < 60
    assert [p.name for p in (tmp_path / "cache" / "runtime").iterdir()] == ["k" * 64 + ".bin"]
    outs, codes = _ask_at_once(2, made, env)                          # cached now: read, not made
    assert codes == [0, 0] and outs == ["binary bytes"] * 2 and made.read_text() == "made\n"


def test_without_a_cache_each_process_makes_its_own(tmp_path):
    env = dict(os.environ, FMIKIT_CACHE_DIR="off")
    made = tmp_path / "made.txt"
    outs, codes = _ask_at_once(2, made, env)
    assert codes == [0, 0] and outs == ["binary bytes"] * 2
    assert made.read_text() == "made\n" * 2
