"""What the subcommands share: the scenario names they offer."""

from footholds.cli import SCENARIO_NAMES
from footholds.terrain import SCENARIOS


def test_the_cli_offers_every_scenario():
    assert sorted(SCENARIO_NAMES) == sorted(SCENARIOS)
