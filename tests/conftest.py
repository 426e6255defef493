"""Test-session set-up shared by every test file."""


def pytest_collection_modifyitems(config, items):
    """Every skip names why (CI prints the reasons with -ra): a skip or skipif mark without a
    reason stops the run here, before it can hide a test silently."""
    import pytest

    for item in items:
        for mark in (*item.iter_markers(name="skip"), *item.iter_markers(name="skipif")):
            reason = mark.kwargs.get("reason") or (mark.args[0] if mark.name == "skip" and mark.args else "")
            if not str(reason).strip():
                raise pytest.UsageError(f"{item.nodeid}: @pytest.mark.{mark.name} needs a reason saying why it skips")
