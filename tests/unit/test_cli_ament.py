"""Executable resolution in ament prefixes and the `fma` entry point's help and errors."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from fma_sim.cli import ament
from fma_sim.cli.errors import CliError
from fma_sim.cli.main import SUBCOMMANDS

FMA = [sys.executable, '-m', 'fma_sim.cli.main']


def make_prefix(root: Path, package: str, exes: list[str], marker: bool = True) -> Path:
    lib = root / 'lib' / package
    lib.mkdir(parents=True)
    for exe in exes:
        (lib / exe).write_text('#!/bin/sh\n')
        (lib / exe).chmod(0o755)
    (lib / 'README').write_text('not executable')
    if marker:
        index = root / ament.MARKERS
        index.mkdir(parents=True, exist_ok=True)
        (index / package).write_text('')
    return root


def test_resolution_searches_prefixes_in_order(tmp_path):
    a = make_prefix(tmp_path / 'a', 'fma_x', ['node1'])
    b = make_prefix(tmp_path / 'b', 'fma_x', ['node1', 'node2'])
    exe = ament.find_executable('fma_x', 'node1', [a, b])
    assert exe.path == a / 'lib' / 'fma_x' / 'node1'
    assert ament.find_executable('fma_x', 'node2', [a, b]).path == b / 'lib/fma_x/node2'
    assert [e.name for e in ament.executables('fma_x', [a, b])] == ['node1', 'node2']


def test_unknown_package_and_executable_list_what_exists(tmp_path):
    a = make_prefix(tmp_path / 'a', 'fma_x', ['node1', 'node2'])
    make_prefix(tmp_path / 'a2', 'fma_hidden', ['n'], marker=False)
    with pytest.raises(CliError, match=r"unknown package 'fma_y'.*did you mean fma_x.*fma packages: fma_x"):
        ament.find_executable('fma_y', 'node1', [a])
    with pytest.raises(CliError, match=r"no executable 'node3' \(it has: node1, node2"):
        ament.find_executable('fma_x', 'node3', [a])
    with pytest.raises(CliError, match='README'):   # not executable: not offered
        ament.find_executable('fma_x', 'README', [a])
    with pytest.raises(CliError, match='unknown package'):   # lib/ without marker
        ament.find_executable('fma_hidden', 'n', [tmp_path / 'a2'])


def test_prefixes_default_to_this_venv(monkeypatch, tmp_path):
    monkeypatch.setenv('AMENT_PREFIX_PATH', f'{tmp_path}/p1{os.pathsep}{tmp_path}/p2')
    assert ament.prefixes() == [tmp_path / 'p1', tmp_path / 'p2']
    monkeypatch.delenv('AMENT_PREFIX_PATH')
    assert ament.prefixes() == [Path(sys.prefix)]
    assert ament.find_executable('fma_sim', 'recorder').path.is_file()


def test_fma_nodes_lists_the_recorder_with_its_docstring():
    out = subprocess.run(FMA + ['nodes'], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    line = next(l for l in out.stdout.splitlines() if ' recorder ' in l)
    assert line.split()[:2] == ['fma_sim', 'recorder']
    assert 'rosbag2' in line
    assert not any(l.split()[1:2] == ['fma'] for l in out.stdout.splitlines())


@pytest.mark.parametrize('command', SUBCOMMANDS)
def test_every_subcommand_has_help(command):
    out = subprocess.run(FMA + [command, '--help'], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0 and f'fma {command}' in out.stdout
    assert len(out.stdout.split()) > 20


@pytest.mark.parametrize('args, message', [
    (['launch', 'nope.yaml'], 'error: nope.yaml: cannot read'),
    (['launch', 'x.yaml', '--duration', '-1'], 'error: --duration must be > 0'),
    (['summary', 'no_such_bag'], 'error: no_such_bag: no such bag'),
    ([], 'usage: fma'),
])
def test_errors_are_one_line_and_exit_2(args, message, tmp_path):
    out = subprocess.run(FMA + args, capture_output=True, text=True, timeout=60, cwd=tmp_path)
    assert out.returncode == 2
    assert message in out.stderr and 'Traceback' not in out.stderr


def test_unknown_executable_in_a_launch_file_starts_nothing(tmp_path):
    f = tmp_path / 'x.yaml'
    f.write_text('nodes:\n  - {package: fma_sim, executable: recorder}\n'
                 '  - {package: fma_sim, executable: no_such_node}\n')
    out = subprocess.run(FMA + ['launch', str(f)], capture_output=True, text=True, timeout=60)
    assert out.returncode == 2
    assert "package fma_sim has no executable 'no_such_node'" in out.stderr
    assert 'recorder' in out.stderr.split('it has:')[1]
    assert 'ready' not in out.stdout + out.stderr
