"""Fixtures for the HTTP service: the real `ftc-api` binary on a free loopback port."""

import pytest

#: Compute budget of the server under test (state-steps): one comparison of the paper at 1 ms,
#: so that generated scenarios stay quick while every code path is reachable.
MAX_WORK = 2 * 60_000 * 17

#: Campaign limits of the server under test: generated campaigns stay small, and the store
#: fills after a few, so repeated POSTs meet the documented 422 instead of exhausting the machine.
MAX_CAMPAIGN_CASES = 8
MAX_CAMPAIGNS = 16


@pytest.fixture(scope="session")
def server_url(start_ftc_api):
    """The service (see `start_ftc_api` in tests/conftest.py) with the limits above."""
    return start_ftc_api(
        "--max-work",
        str(MAX_WORK),
        "--timeout",
        "30",
        "--max-campaign-cases",
        str(MAX_CAMPAIGN_CASES),
        "--max-campaigns",
        str(MAX_CAMPAIGNS),
    )
