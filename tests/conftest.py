from pathlib import Path
import signal
import threading

import pytest

from footstep_ltl import load

DATA = Path(__file__).parent / "data"


def pytest_configure(config):
    """Ctrl-C as from a terminal. Tests send SIGINT to the programs they start; a suite started
    in the background (bash runs a command with ``&`` and no job control with SIGINT ignored,
    and every child inherits that) would make those programs deaf to it, so a test would wait
    for a stop that never comes. The suite's processes take Python's default handler back,
    and the programs they start begin with SIGINT at its default (bash's manual, "Signals")."""
    if threading.current_thread() is threading.main_thread() and \
            signal.getsignal(signal.SIGINT) == signal.SIG_IGN:
        signal.signal(signal.SIGINT, signal.default_int_handler)


@pytest.fixture(autouse=True)
def _fresh_process_caches():
    """Each test starts without the footstep builds, polishes and fast trace checks that
    earlier tests left in this process: a test that plants a fault in the footstep model, the
    polish or the trace check sees it, not an answer kept from before."""
    from footstep_ltl import polish, verify
    from footstep_ltl.encodings import footstep
    footstep._BUILT.clear()
    polish._MODELS.clear()
    polish._POLISHED.clear()
    verify._FAST.clear()
    verify._kept_translation.cache_clear()
    yield


@pytest.fixture(scope="session")
def quad():
    """A small test map on which horizons of 5 to 6 satisfy most formulas (solves < 1 s)."""
    return load(DATA / "quad.toml")


@pytest.fixture(scope="session")
def quad_fixed(quad):
    """The test map on the fixed-heading base model (every footstep keeps the start's heading:
    no sin/cos segments), for the tests of the LTL layer: what they check (the encodings'
    agreement, the semantics of each operator) acts on H alone, and the fixed-heading model
    solves these instances two to four times sooner. The base model's own tests use ``quad``."""
    return quad.with_(heading="fixed")


@pytest.fixture(scope="session")
def until_small():
    """The paper's map A at a horizon of 7 (the until scenario cut short)."""
    return load("paper-until").with_(horizon=7)


@pytest.fixture
def spot_in_process(monkeypatch):
    """Spot's word acceptance (verify.spot_accepts with no time limit) in this process: the same
    verdict, without forking a memory-bounded process for each of many short words."""
    from footstep_ltl import verify
    monkeypatch.setattr(verify, "MEMORY_LIMIT", None)
