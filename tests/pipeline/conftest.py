"""The one full pipeline run shared by the end-to-end tests of tests/pipeline (session scope)."""
import pytest

from snakemake_workspace import make_workspace, run_snakemake


@pytest.fixture(scope="session")
def built(tmp_path_factory):
    """A scratch copy of the repository after a complete `snakemake -j2` (every figure and result)."""
    workspace = make_workspace(tmp_path_factory.mktemp("run1"))
    run_snakemake(workspace)
    return workspace
