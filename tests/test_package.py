import aeroqp


def test_version_matches_pyproject():
    import pathlib

    import tomllib

    root = pathlib.Path(__file__).resolve().parents[1]
    meta = tomllib.loads((root / "pyproject.toml").read_text())
    assert aeroqp.__version__ == meta["project"]["version"]
