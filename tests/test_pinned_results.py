"""The paper loop's results are pinned bit for bit (see tests/pinned_results.py)."""
import json

from pinned_results import PIN, compute


def test_results_are_bit_identical_to_the_pin(fmus):
    pinned = json.loads(PIN.read_text())
    assert compute() == pinned
