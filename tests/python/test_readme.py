"""README.md's Python block runs as written."""
from __future__ import annotations

import pathlib
import re

import numpy as np

README = pathlib.Path(__file__).resolve().parents[2] / "README.md"


def test_readme_python_block_runs():
    text = README.read_text()
    section = text.split("\n## Python: `import ik6r`\n", 1)[1].split("\n## ", 1)[0]
    block = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    scope: dict = {}
    exec(compile(block, "README.md", "exec"), scope)
    assert scope["joints"].shape == (10000, 8, 6) and scope["status"].shape == (10000, 8)
    assert np.array_equal(scope["joints"][0], scope["sol"].joints)
    assert scope["q"].shape == (6,)
