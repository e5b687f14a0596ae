# Copyright 2026 The wpfcbf_ros authors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""Optional dependencies: import them, or say how to install them."""

import importlib
from types import ModuleType
from typing import Sequence

__all__ = ['MissingDependencyError', 'import_optional']


class MissingDependencyError(RuntimeError):
    """An optional dependency a command needs is not installed; the message says how to fix it."""


def import_optional(module: str, packages: Sequence[str], hint: str) -> ModuleType:
    """
    Import ``module``, or raise :class:`MissingDependencyError` with ``hint``.

    Only a missing distribution of ``packages`` (top-level names, e.g. ``cyclonedds``) is
    reported so; any other import error is a bug and propagates.
    """
    try:
        return importlib.import_module(module)
    except ModuleNotFoundError as exc:
        if (exc.name or '').split('.')[0] not in packages:
            raise
        raise MissingDependencyError(hint) from None
