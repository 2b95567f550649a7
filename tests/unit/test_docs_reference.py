"""The generated docs pages (tools/docs_reference.py) cover every topic and fma command; the
docs build (make docs-build, strict) also runs the node page, which constructs every node."""
from __future__ import annotations

import sys
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / 'tools'))
import docs_reference  # noqa: E402

from fma_msgs_py import topics  # noqa: E402
from fma_sim.cli.main import SUBCOMMANDS  # noqa: E402


def test_topics_page_lists_every_topic_and_qos_profile():
    page = docs_reference.topics_markdown()
    for spec in topics.ALL_TOPICS:
        assert f'| `{spec.pattern}` | {spec.msg_type.replace("/msg/", "/")} |' in page
    for kind in topics.QosKind:
        assert f'\n| {kind.value} | ' in page


def test_cli_page_has_every_subcommand_help():
    page = docs_reference.cli_markdown()
    for name in SUBCOMMANDS:
        assert f'\n## fma {name}\n' in page
    assert 'NAME:=VALUE' in page          # fma launch takes ROS launch arguments


def test_every_docs_page_is_in_the_nav():
    config = yaml.safe_load((ROOT / 'mkdocs.yml').read_text().replace('!!python', ''))

    def pages(nav) -> list[str]:
        out = []
        for item in nav:
            if isinstance(item, str):
                out.append(item)
            else:
                for value in item.values():
                    out += pages(value) if isinstance(value, list) else [value]
        return out
    listed = set(pages(config['nav']))
    written = {str(p.relative_to(ROOT / 'docs')) for p in (ROOT / 'docs').rglob('*.md')}
    assert written <= listed, written - listed
