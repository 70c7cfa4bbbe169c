"""``synvis reproduce``: the paper's evaluation in one resumable run and one report
(budgets, the parts, the verdicts, report.md and a self-contained report.html)."""
