"""Parameter sets of the paper (tumor: Tables 2 and 4; biofilm: Table 3) with provenance."""

from swellgrow.parameters.sets import Parameter, ParameterSet, available, load

__all__ = ["Parameter", "ParameterSet", "available", "load"]
