"""Reading scenario files and writing exports."""

from coordspace.io.scenario_file import demo_scenario_path, load_scenario, scenario_from_dict

__all__ = ["demo_scenario_path", "load_scenario", "scenario_from_dict"]
