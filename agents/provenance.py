"""Where a result came from: the one implementation is :mod:`predictor._lib.provenance` (the lowest
package, so the predictor and env benchmark reports record it too); re-exported here for the
agents' model configs."""

from predictor._lib.provenance import LIBRARIES, git_revision, package_version, provenance

__all__ = ["LIBRARIES", "git_revision", "package_version", "provenance"]
