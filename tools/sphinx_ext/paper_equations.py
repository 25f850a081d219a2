"""Number the paper's equations with the paper's numbers.

Sphinx numbers labelled display equations 1, 2, 3, ... in the order it reads them.
The book quotes the paper's equations, so an equation labelled ``eq<N>`` (or
``eq<N>-<anything>``, for a second display of the same equation) is given the
number N, and ``{eq}`` references to it read "(N)" on every page. Other labels
keep Sphinx's running numbers. Needs ``math_numfig: false`` (numbers from the
math domain, not per-chapter figure numbering).
"""
import re

from sphinx.domains.math import MathDomain
from sphinx.util import logging

logger = logging.getLogger(__name__)
PAPER_LABEL = re.compile(r"eq(\d+)(?:-[\w-]+)?")


def _note_equation(self, docname, labelid, location=None):
    m = PAPER_LABEL.fullmatch(labelid)
    if m is None:
        return _original(self, docname, labelid, location)
    if labelid in self.equations and self.equations[labelid][0] != docname:
        logger.warning("duplicate label of equation %s, other instance in %s", labelid,
                       self.equations[labelid][0], location=location)
    self.equations[labelid] = (docname, int(m.group(1)))


_original = MathDomain.note_equation


def setup(app):
    MathDomain.note_equation = _note_equation
    return {"parallel_read_safe": True, "parallel_write_safe": True}
