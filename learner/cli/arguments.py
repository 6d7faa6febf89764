"""Argument types shared by the subcommands."""

from __future__ import annotations

import argparse


def seed(text: str) -> int:
    """A seed: a non-negative integer (numpy's generators take no other), named when refused."""
    try:
        value = int(text)
    except ValueError:
        value = -1
    if value < 0:
        raise argparse.ArgumentTypeError(f"a seed is a non-negative integer, got {text!r}")
    return value
