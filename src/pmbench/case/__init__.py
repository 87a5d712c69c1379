"""Cases: the data model (:mod:`.model`), reading a TOML file (:mod:`.read`)
and validating its content (:mod:`.validate`)."""

from .model import BOUNDARIES, INITIAL_KINDS, Case, CaseError, Domain, Initial, Run
from .validate import case_from_dict, load_case_file

__all__ = ["BOUNDARIES", "INITIAL_KINDS", "Case", "CaseError", "Domain", "Initial", "Run", "case_from_dict",
           "load_case_file"]
