"""vib.profile_cache: spline fits cached by content; a hit gives the same bits, a change refits."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import vib.profile
import vib.profile_curves as curves
from vib.profile import Profile, load_profile


@pytest.fixture
def cache(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    folder = tmp_path / "cache"
    monkeypatch.setenv("VIB_PROFILE_CACHE", str(folder))
    return folder


@pytest.fixture
def fits(monkeypatch: pytest.MonkeyPatch) -> list[str]:
    """The channels vib.profile fits (rather than takes from the cache), in order."""
    calls: list[str] = []
    real = vib.profile.fit_curve

    def counting(spec: curves.CurveSpec, times: np.ndarray, values: np.ndarray) -> curves.FitResult:
        calls.append(spec.treatment)
        return real(spec, times, values)

    monkeypatch.setattr(vib.profile, "fit_curve", counting)
    return calls


def write(folder: Path, noise_seed: int = 1, smooth: str = "treatment: smooth") -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    t = np.arange(3000) * 0.01
    rng = np.random.default_rng(noise_seed)
    y = np.sin(t) + 0.05 * rng.standard_normal(t.size)
    rows = "\n".join(f"{a:.17g},{b:.17g},{c:.17g},{d:.17g}" for a, b, c, d in zip(t, y, np.cos(t), np.round(y), strict=True))
    (folder / "p.csv").write_text("time,noisy,clean,state\n" + rows + "\n")
    (folder / "p.yaml").write_text(
        f"channels:\n  noisy: {{unit: deg, {smooth}}}\n  clean: {{unit: 1, treatment: interpolate, degree: 5}}\n"
        "  state: {unit: 1, treatment: hold}\n"
    )
    return folder / "p"


def outputs(profile: Profile) -> dict[str, bytes]:
    x = np.linspace(profile.start, profile.stop, 7777)
    out = {}
    for name in profile.channels:
        for nu in range(4):
            out[f"{name}/{nu}"] = profile.evaluate(name, x, nu).tobytes()
    return out


def test_a_cache_hit_gives_the_same_bits_without_fitting(cache: Path, fits: list[str], tmp_path: Path) -> None:
    stem = write(tmp_path / "a")
    first = load_profile(stem)
    assert fits == ["smooth", "interpolate", "hold"]
    assert len(list(cache.glob("*.npz"))) == 2  # the two splines; a hold is not worth caching
    fits.clear()
    again = load_profile(stem)
    assert fits == ["hold"]  # both splines came from the cache
    assert outputs(again) == outputs(first)
    assert again.channels == first.channels  # summary (lam), residuals, continuity
    # the same file content elsewhere is the same key
    copy = tmp_path / "b"
    copy.mkdir()
    for name in ("p.csv", "p.yaml"):
        (copy / name).write_bytes((tmp_path / "a" / name).read_bytes())
    fits.clear()
    assert outputs(load_profile(copy / "p")) == outputs(first)
    assert fits == ["hold"]


def test_a_changed_data_file_or_option_is_fitted_again(cache: Path, fits: list[str], tmp_path: Path) -> None:
    stem = write(tmp_path / "a")
    first = load_profile(stem)
    fits.clear()
    changed = load_profile(write(tmp_path / "a", noise_seed=2))  # same path, new content
    assert fits == ["smooth", "interpolate", "hold"]
    assert outputs(changed)["noisy/0"] != outputs(first)["noisy/0"]
    assert len(list(cache.glob("*.npz"))) == 4
    fits.clear()
    load_profile(write(tmp_path / "a", noise_seed=2, smooth="treatment: smooth, lam: 0.001"))
    assert fits == ["smooth", "hold"]  # the interpolated channel's key did not change


def test_windowed_fits_are_cached_apart_from_whole_series_fits(
    cache: Path, fits: list[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    stem = write(tmp_path / "a")
    whole = load_profile(stem)
    monkeypatch.setattr(curves, "WHOLE_SERIES_MAX", 1000)
    monkeypatch.setattr(curves, "WINDOW_CORE", 700)
    fits.clear()
    windowed = load_profile(stem)
    assert fits == ["smooth", "interpolate", "hold"]  # other window sizes: other keys
    assert "windowed" in windowed.channel("noisy").smoothing
    assert "windowed" not in whole.channel("noisy").smoothing
    fits.clear()
    assert outputs(load_profile(stem)) == outputs(windowed)
    assert fits == ["hold"]


def test_an_unreadable_entry_is_fitted_again_and_off_disables(
    cache: Path, fits: list[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    stem = write(tmp_path / "a")
    first = load_profile(stem)
    for entry in cache.glob("*.npz"):
        entry.write_bytes(b"not a zip file")
    fits.clear()
    assert outputs(load_profile(stem)) == outputs(first)
    assert fits == ["smooth", "interpolate", "hold"]
    off = tmp_path / "off"
    monkeypatch.setenv("VIB_PROFILE_CACHE", "off")
    fits.clear()
    load_profile(write(off, noise_seed=5))
    load_profile(off / "p")
    assert fits == ["smooth", "interpolate", "hold"] * 2
    assert not list(cache.glob(".*tmp"))  # no temporary file left behind


def test_the_default_folder_is_the_xdg_user_cache(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from vib.profile_cache import cache_folder

    monkeypatch.delenv("VIB_PROFILE_CACHE", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert cache_folder() == tmp_path / "vib" / "profiles"
    monkeypatch.delenv("XDG_CACHE_HOME")
    assert cache_folder() == Path.home() / ".cache" / "vib" / "profiles"
