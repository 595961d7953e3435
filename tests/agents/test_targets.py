"""Random training targets: every one drawn is a valid polygon."""

import numpy as np
import shapely

import agents.targets as targets
from sandbox.core.catalog import load
from tests.helpers import pinched


def test_a_wide_target_that_rounding_would_break_is_drawn_again(monkeypatch):
    # a square with a slit 1e-6 wide: valid as drawn, self-touching once shrunk and rounded to 4 decimals
    slit = [[0, 0], [1, 0], [1, 1], [0.5000005, 1], [0.5000005, 0.3], [0.4999995, 0.3], [0.4999995, 1], [0, 1]]
    assert shapely.Polygon(slit).is_valid
    square = [[-0.5, -0.5], [0.5, -0.5], [0.5, 0.5], [-0.5, 0.5]]
    drawn = iter([(slit, []), (square, [])])
    monkeypatch.setattr(targets, "random_target", lambda rng: next(drawn))
    s = targets.wide_scenario(load("paper-exp1-n4"), np.random.default_rng(0))
    assert shapely.Polygon(s.target).is_valid and len(s.target) == 4


def test_thin_targets_are_corridors_and_rooms_a_few_disks_wide_that_fit_the_world():
    rng = np.random.default_rng(4)
    base = load("paper-exp1-n4")
    corridors = 0
    for _ in range(60):
        s = targets.wide_scenario(base, rng, thin=1.0)
        poly, r = s.target_polygon(), s.coverage_radius
        assert poly.is_valid and not s.holes and np.max(np.hypot(*np.array(s.target).T)) <= 0.95 + 1e-9
        assert 0.4 - 0.05 <= s.count * np.pi * r * r / poly.area <= 1.6 + 0.05 or s.count in (2, 32)
        corridors += poly.buffer(-2 * r).is_empty  # no room: a corridor at most 4r wide
        assert not poly.buffer(-1.05 * r).is_empty  # a disk fits inside (passages are 2.2r and up)
    assert 15 <= corridors <= 45  # about half corridors, half rooms


def test_the_sparse_mix_draws_small_swarms_on_large_targets_and_short_comm_ranges():
    rng, base = np.random.default_rng(6), load("paper-exp1-n4")
    wide = [targets.wide_scenario(base, rng) for _ in range(150)]
    sparse = [targets.wide_scenario(base, rng, **targets.WIDE_MIXES["sparse"]) for _ in range(150)]

    def share(s):  # what the swarm's disks could cover of the target
        return s.count * np.pi * s.coverage_radius**2 / s.target_polygon().area

    def hops(s):  # comm range in coverage radii
        return s.comm_range / s.coverage_radius

    assert min(map(share, wide)) > 0.3  # the wide mix: 40-160%, give or take the world's edge and rounding
    assert np.mean([share(s) < 0.3 for s in sparse]) > 0.15  # sparse: a log scale from 15% (the world caps large ones)
    short = [np.mean([hops(s) < 3 for s in mix]) for mix in (wide, sparse)]  # comm range under 3r
    assert short[1] > 1.5 * short[0]
    for s in sparse:
        poly = s.target_polygon()
        assert poly.is_valid and 2 <= s.count <= 32 and 2 * s.coverage_radius - 1e-3 <= s.comm_range <= 1.0


def test_the_fragments_mix_draws_comm_ranges_of_at_most_six_radii_and_thin_targets_half_the_time(monkeypatch):
    thin = []
    draw = targets.thin_target
    monkeypatch.setattr(targets, "thin_target", lambda rng, r, *a: thin.append(r) or draw(rng, r, *a))
    rng, base = np.random.default_rng(8), load("paper-exp1-n4")
    drawn = [targets.wide_scenario(base, rng, **targets.WIDE_MIXES["fragments"]) for _ in range(120)]
    hops = np.array([s.comm_range / s.coverage_radius for s in drawn])
    assert hops.min() >= 2 - 1e-2 and hops.max() <= 6 + 1e-2  # rounded to 4 decimals
    assert np.mean(hops < 3.5) > 0.35  # log-uniform in 2r-6r: about half under 3.5r
    assert 40 <= len(set(thin)) <= 80  # a thin target in about half the draws (one radius each, redraws repeat it)


def test_the_sparse_small_mix_adds_a_few_disks_that_must_overlap_to_fill_a_target():
    base = load("paper-exp1-n4")

    def tight(mix):  # 2-5 UAVs whose disks could cover 60-120% of the target
        rng = np.random.default_rng(9)
        drawn = [targets.wide_scenario(base, rng, **targets.WIDE_MIXES[mix]) for _ in range(300)]
        shares = np.array([s.count * np.pi * s.coverage_radius**2 / s.target_polygon().area for s in drawn])
        counts = np.array([s.count for s in drawn])
        assert counts.max() > 16 and (shares < 0.3).any()  # both keep the sparse mix's range
        return ((counts <= 5) & (shares >= 0.6 - 1e-3) & (shares <= 1.2 + 1e-3)).mean()

    sparse, small, half = tight("sparse"), tight("sparse+small"), tight("sparse+small-half")
    assert small >= sparse + 0.15  # a quarter of the draws, less those the smallest target size caps
    assert half >= small + 0.15  # half of them


def test_the_narrow_mix_draws_targets_with_passages_a_disk_cannot_pass():
    rng, base = np.random.default_rng(13), load("paper-exp1-n4")
    drawn = [targets.wide_scenario(base, rng, **targets.WIDE_MIXES["sparse+small+narrow"]) for _ in range(150)]
    assert any(pinched(s.target_polygon(), s.coverage_radius) for s in drawn)


def test_the_few_mix_adds_a_few_disks_on_targets_far_larger_than_they_can_cover():
    base = load("paper-exp1-n4")

    def few_and_tight(mix):  # 2-5 UAVs on a target they could cover under 15% of, and 60-120% of
        rng = np.random.default_rng(14)
        drawn = [targets.wide_scenario(base, rng, **targets.WIDE_MIXES[mix]) for _ in range(400)]
        shares = np.array([s.count * np.pi * s.coverage_radius**2 / s.target_polygon().area for s in drawn])
        few = np.array([s.count for s in drawn]) <= 5
        return (few & (shares < 0.15)).mean(), (few & (shares >= 0.6 - 1e-3) & (shares <= 1.2 + 1e-3)).mean()

    (sparse_few, small_tight), (few, few_tight) = few_and_tight("sparse+small"), few_and_tight("sparse+small+few")
    assert sparse_few <= 0.01 and few >= 0.04  # about 0.75 * 0.2 * 0.49 of the draws
    assert small_tight >= 0.25 and few_tight >= 0.2  # the small draws stay: a quarter of the draws, and more


def test_the_dense_mix_adds_many_disks_that_could_cover_the_target_several_times_over():
    base = load("paper-exp1-n4")

    def dense(mix):  # 8+ UAVs whose disks could cover the target 1.6 times over or more, and the small draws
        rng = np.random.default_rng(15)
        drawn = [targets.wide_scenario(base, rng, **targets.WIDE_MIXES[mix]) for _ in range(400)]
        shares = np.array([s.count * np.pi * s.coverage_radius**2 / s.target_polygon().area for s in drawn])
        counts = np.array([s.count for s in drawn])
        return ((counts >= 8) & (shares >= 1.6)).mean(), ((counts <= 5) & (shares < 0.15)).mean()

    (plain, plain_few), (more, few) = dense("sparse+small+few"), dense("sparse+small+few+dense")
    assert plain <= 0.02 and more >= 0.08  # about 0.75 * 0.8 * 0.25 of the draws, most of them inside the world
    assert few >= 0.04 and plain_few >= 0.04  # the few draws stay
    half, half_few = dense("sparse+small+few+dense-half")
    assert half >= 1.6 * more and half_few >= 0.04  # the dense draws half the rest instead of a quarter
    only, none_few = dense("dense")
    assert only >= 0.9 and none_few == 0  # the dense draws alone (a few capped by the world's size)


def test_the_close_mix_gives_a_fifth_of_its_draws_comm_ranges_under_a_disk_diameter():
    base = load("paper-exp1-n4")

    def short(mix):
        rng = np.random.default_rng(16)
        drawn = [targets.wide_scenario(base, rng, **targets.WIDE_MIXES[mix]) for _ in range(300)]
        return np.array([s.comm_range / s.coverage_radius for s in drawn])

    plain, close = short("sparse+small+few+dense"), short("sparse+small+few+dense+close")
    assert plain.min() >= 2 - 1e-2  # the 2r-1.0 (rounded to 4 places)
    assert 0.12 <= (close < 2 - 1e-2).mean() <= 0.28 and close.min() >= 1.2 - 1e-2


def test_the_frames_mix_sizes_a_quarter_of_its_swarms_for_frames_and_leaves_the_other_mixes_as_drawn(monkeypatch):
    base, rng, drawn_frames = load("paper-exp1-n4"), np.random.default_rng(18), []
    frame_target = targets.frame_target

    def spy(rng, radius):  # records every frame the mix draws
        drawn = frame_target(rng, radius)
        drawn_frames.extend([drawn] if drawn else [])
        return drawn

    monkeypatch.setattr(targets, "frame_target", spy)
    drawn = [
        targets.wide_scenario(base, rng, **targets.WIDE_MIXES["sparse+small+few+dense+frames"]) for _ in range(300)
    ]
    rings = [tuple(tuple(p) for p in ring) for ring, _ in drawn_frames]
    framed = [s for s in drawn if s.target in rings]
    assert len(framed) == len(drawn_frames) and 0.18 <= len(framed) / 300 <= 0.32  # a quarter of the draws
    shares = np.array([s.count * np.pi * s.coverage_radius**2 / s.target_polygon().area for s in framed])
    counts = np.array([s.count for s in framed])
    inside = (shares >= 0.04 * 0.9) & (shares <= 1.6 * 1.1)
    assert np.all(inside | (counts == 2) | (counts == 32))  # sized for FRAME_SHARES, as far as 2-32 UAVs allow
    assert (shares < 0.2).mean() >= 0.25 and (shares > 0.6).mean() >= 0.15  # strung along them, and filling them
    assert sum(bool(s.holes) for s in framed) >= 0.3 * len(framed)  # closed ones among them
    plain, again = np.random.default_rng(19), np.random.default_rng(19)
    mix = targets.WIDE_MIXES["sparse+small+few+dense"]
    for _ in range(40):  # frames 0 draws nothing: the mixes without frames draw as before
        assert targets.wide_scenario(base, plain, **mix) == targets.wide_scenario(base, again, **mix, frames=0.0)
