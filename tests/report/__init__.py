"""Tests of hipstudy.report."""
