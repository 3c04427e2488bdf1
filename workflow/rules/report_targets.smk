# The report pages belong to the pipeline's targets (rule all), and the closing note printed
# by the Snakefile's onsuccess. Functions only: the rules are in report.smk.
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

REPORT_PAGES = [f"{RESULTS}/report/summary.html", f"{RESULTS}/report/provenance.html"]
_targets_without_report_pages = final_targets


def final_targets():
    """common.smk's targets and the report pages."""
    return _targets_without_report_pages() + REPORT_PAGES


def closing_summary() -> str:
    """Headline numbers and where the figures, summary.json and the report are."""
    from analysis.present.report_pages import closing_note

    return closing_note(RESULTS)
