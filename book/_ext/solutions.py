"""On the site, exercise solutions sit behind a "Show solution" toggle.

A code cell tagged ``solution`` (the course's convention; the student edition stubs it) is hidden
the way myst-nb hides a cell tagged ``hide-input``: its source goes into a closed ``<details>``
whose summary reads "Show solution" / "Hide solution". Its output, if any, stays visible. The
notebooks need no extra tag or metadata, so JupyterLab and nbval see them unchanged.

Runs just before myst-nb's ``HideInputCells`` post-transform (priority 199), which does the
wrapping; a cell's own ``hide-*`` tag or ``mystnb.code_prompt_show`` metadata wins.
"""

from __future__ import annotations

from docutils import nodes
from sphinx.transforms.post_transforms import SphinxPostTransform

from sbrlib.course.contract import SOLUTION_TAG


class HideSolutions(SphinxPostTransform):
    default_priority = 198  # myst_nb.sphinx_.HideInputCells is 199
    formats = ("html",)

    def run(self, **kwargs) -> None:
        config = self.app.config
        for node in self.document.findall(nodes.container):
            if node.get("nb_element") != "cell_code":
                continue
            metadata = node.get("cell_metadata") or {}
            if SOLUTION_TAG not in metadata.get("tags", []) or node.get("hide_mode"):
                continue
            node["hide_mode"] = "input"
            cell_config = metadata.get("mystnb", {})
            node["prompt_show"] = cell_config.get("code_prompt_show",
                                                  config.solution_prompt_show)
            node["prompt_hide"] = cell_config.get("code_prompt_hide",
                                                  config.solution_prompt_hide)
            node["classes"].append("solution")


def setup(app):
    app.add_config_value("solution_prompt_show", "Show solution", "html")
    app.add_config_value("solution_prompt_hide", "Hide solution", "html")
    app.add_post_transform(HideSolutions)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
