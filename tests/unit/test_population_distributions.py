"""Distributions of Monte Carlo inputs: parsing, seeded chunks, summaries."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pycrash_data.population.distributions import (
    CHUNK_SAMPLES,
    Distribution,
    chunk_seeds,
    chunk_sizes,
    parse_distribution,
    quantity_generator,
    summarize,
    unwrap_angles_deg,
)


@pytest.mark.parametrize(("text", "kind", "args"), [
    ("uniform(0.05,0.2)", "uniform", (0.05, 0.2)),
    (" normal( -55 , 5 ) ", "normal", (-55.0, 5.0)),
    ("triangular(20, 30, 40)", "triangular", (20.0, 30.0, 40.0)),
    ("const(0.3)", "const", (0.3,)),
    ("fixed(12)", "const", (12.0,)),
    ("0.25", "const", (0.25,)),
    ("-3e1", "const", (-30.0,)),
])
def test_parse(text, kind, args):
    assert parse_distribution(text) == Distribution(kind, args)


@pytest.mark.parametrize(("text", "message"), [
    ("gauss(1,2)", "expected uniform"),
    ("uniform(1)", "takes 2 parameter"),
    ("uniform(2,1)", "a <= b"),
    ("normal(0,-1)", "sd >= 0"),
    ("triangular(0,5,4)", "mode <= b"),
    ("uniform(a,b)", "must be numbers"),
    ("nan", "finite"),
    ("uniform(0,inf)", "finite"),
])
def test_parse_errors_say_what_is_expected(text, message):
    with pytest.raises(ValueError, match=message):
        parse_distribution(text)


@given(a=st.floats(-1e6, 1e6), width=st.floats(0, 1e6), n=st.integers(1, 200), seed=st.integers(0, 2**32))
@settings(max_examples=50, deadline=None)
def test_uniform_and_triangular_stay_in_their_support(a, width, n, seed):
    rng = np.random.default_rng(seed)
    b = a + width
    x = Distribution("uniform", (a, b)).sample(rng, n)
    assert x.shape == (n,) and np.all((x >= a) & (x <= b))
    t = Distribution("triangular", (a, a + width / 3, b)).sample(rng, n)
    assert np.all((t >= a) & (t <= b))


def test_zero_width_distributions_are_constant():
    rng = np.random.default_rng(0)
    for text in ("uniform(2,2)", "normal(2,0)", "triangular(2,2,2)", "const(2)"):
        assert np.all(parse_distribution(text).sample(rng, 10) == 2.0), text


def test_chunks_depend_only_on_the_number_of_samples():
    assert chunk_sizes(1) == [1]
    assert chunk_sizes(CHUNK_SAMPLES) == [CHUNK_SAMPLES]
    assert chunk_sizes(2 * CHUNK_SAMPLES + 5) == [CHUNK_SAMPLES, CHUNK_SAMPLES, 5]
    with pytest.raises(ValueError):
        chunk_sizes(0)


def test_streams_are_per_chunk_and_per_quantity():
    seeds = chunk_seeds(7, 3)
    again = chunk_seeds(7, 3)
    draw = [quantity_generator(s, "restitution").random(4) for s in seeds]
    assert np.array_equal(draw[1], quantity_generator(again[1], "restitution").random(4))
    assert not np.array_equal(draw[0], draw[1])                      # chunks independent
    other = quantity_generator(seeds[0], "friction").random(4)
    assert not np.array_equal(draw[0], other)                        # quantities independent
    # the first chunks do not depend on how many chunks there are
    assert np.array_equal(quantity_generator(chunk_seeds(7, 10)[0], "restitution").random(4), draw[0])


def test_summary_percentiles_interpolate_linearly():
    # Source: definition of the percentile with linear interpolation between order statistics
    # (Hyndman & Fan 1996, type 7; numpy's and DuckDB quantile_cont's): for 0, 1, ..., 100 the
    # p-th percentile is p. Exact.
    s = summarize(np.arange(101.0))
    assert (s.n, s.mean, s.p10, s.p50, s.p90) == (101, 50.0, 10.0, 50.0, 90.0)
    s = summarize([1.0, np.nan, 3.0])
    assert s.n == 2 and s.p50 == 2.0
    empty = summarize([np.nan])
    assert empty.n == 0 and empty.as_dict() == {"mean": None, "p10": None, "p50": None, "p90": None}


def test_summary_converts_units():
    # Source: 1 mph = 0.44704 m/s exactly.
    d = summarize([0.44704, 0.44704]).as_dict("speed", "mph")
    assert d["p50"] == pytest.approx(1.0, rel=1e-15)


def test_angles_unwrap_around_their_circular_mean():
    a = np.array([179.0, -179.0, 178.0, np.nan])
    u = unwrap_angles_deg(a)
    assert np.allclose(u[:3] % 360.0, a[:3] % 360.0) and np.isnan(u[3])
    assert np.ptp(u[:3]) == pytest.approx(3.0)
