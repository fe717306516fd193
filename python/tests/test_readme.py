"""The README's "From Python" example runs as printed."""

import pathlib
import re

README = pathlib.Path(__file__).resolve().parents[2] / "README.md"


def test_readme_example_runs():
    text = README.read_text()
    section = text.split("## From Python", 1)[1].split("\n## ", 1)[0]
    blocks = re.findall(r"```python\n(.*?)```", section, re.S)
    assert len(blocks) == 1
    namespace = {}
    exec(compile(blocks[0], "README.md", "exec"), namespace)   # runs at the repository root
    assert namespace["table"].certificate["certified"]
    assert len(namespace["frame"]) == 8 and len(namespace["rows"]) == 5
    assert 1000 < namespace["fit"].values["tension"] < 1100
