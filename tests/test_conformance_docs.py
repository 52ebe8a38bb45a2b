"""docs/CONFORMANCE.md lists what the code checks: every check of fmikit.check and fmikit.conformance with
the clause it fails by, every house rule in the code's words, every clause with its sections."""
import re
from pathlib import Path

from fmikit import check, conformance
from fmikit.conformance.rules import CLAUSES, HOUSE_RULES

DOC = (Path(__file__).resolve().parent.parent / "docs" / "CONFORMANCE.md").read_text()


def _tables():
    """{header's first cell: [{first cell: the row's cells}, ...] of the page's tables, in order}."""
    tables, rows, head = {}, None, None
    for line in DOC.splitlines() + [""]:
        if line.startswith("|"):
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            if rows is None:
                rows, head = {}, cells[0]
            elif not line.startswith("|---"):
                rows[cells[0].strip("`")] = cells
        elif rows is not None:
            tables.setdefault(head, []).append(rows)
            rows = None
    return tables


def _rows(head, which=0):
    return _tables()[head][which]


def _sections(key):
    c = CLAUSES[key]
    return f"§{c.fmi2} / §{c.fmi3}"


def test_every_check_is_listed_with_its_clause():
    checks, suite = _rows("check", 0), _rows("check", 1)          # fmikit.check's table, then conformance's
    assert list(suite) == list(conformance.CHECKS)
    for name in conformance.CHECKS:
        assert _sections(conformance.CHECK_CLAUSES[name]) in suite[name][2], (name, suite[name])
    assert set(checks) == {"open", *check.STATIC_CLAUSES, *check.FUNCTIONS}
    for name, key in {**check.STATIC_CLAUSES, **check.CHECK_CLAUSES}.items():
        assert _sections(key) in checks[name][2], (name, checks[name])


def test_every_model_exchange_check_is_listed_with_its_clause():
    from fmikit.conformance import checks_me
    me = _rows("check", 2)                                          # the Model Exchange checks' table
    assert list(me) == list(checks_me.CHECKS)
    for name in checks_me.CHECKS:
        assert _sections(checks_me.CHECK_CLAUSES[name]) in me[name][2], (name, me[name])


def test_every_house_rule_is_listed_as_the_code_words_it():
    rows = _rows("rule")
    for rule, text in HOUSE_RULES.items():
        assert rows[rule][1] == text, rule
    named = set(re.findall(r"`([a-z-]+)`", DOC)) & set(HOUSE_RULES)
    assert named == set(HOUSE_RULES)


def test_every_clause_is_listed_with_its_sections():
    rows = _rows("key")
    assert set(rows) == set(CLAUSES)
    for key, c in CLAUSES.items():
        assert rows[key][1:4] == [f"§{c.fmi2}", f"§{c.fmi3}", c.title], key
