"""Screening many pre-crash cases: cases in, one summary row per case x set x variant out.

cases.py    where cases come from (CSV directory, long table, per-case table); blocks, sample buffers
design.py   cases generated from the built-in manoeuvres (model.manoeuvres; grids, seeded draws)
factors.py  a design's factors: units, kinds, the rule a value obeys (a case table's occupant columns too)
occupants.py  occupant factors of a design or case table (preset or drawn population, sex, size, backrest) -> per-case overrides
population.py body-size distributions by sex (config/population.yaml) and their truncated draws
plan.py     settings, variants and deterministic partitions; one partition's run
execute.py  embedded / Dask execution, resume, progress
results.py  result schema, atomic partition files, merge, flags, summary and histogram
"""

from ._cases import (
    Case,
    CaseTable,
    DirectorySource,
    LongTableSource,
    check_table_occupants,
    open_cases,
    read_case_table,
)
from ._design import Design, DesignSource, load_design, parse_design
from ._execute import Outcome, Progress, execute, prepare, trajectories
from ._occupants import check_against as check_occupants
from ._plan import Plan, RunSettings, Variant, make_settings, run_partition

__all__ = [
    "Case", "CaseTable", "DirectorySource", "LongTableSource", "open_cases", "read_case_table", "check_table_occupants",
    "Design", "DesignSource", "load_design", "parse_design",
    "Outcome", "Progress", "execute", "prepare", "trajectories", "check_occupants",
    "Plan", "RunSettings", "Variant", "make_settings", "run_partition",
]
