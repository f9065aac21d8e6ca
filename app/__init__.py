"""RSO Planner: wind drift, ballistic zones and launch / no-launch rules for HPR flights."""

__version__ = "0.1.0"

# The model version stored with every assessment so a re-run can be checked against it.
MODEL_VERSION = f"rso-planner-model/{__version__}"
