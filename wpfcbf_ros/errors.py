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

"""Exception types of wpfcbf_ros; each subclasses a builtin so callers can catch either."""

from typing import Any, Tuple

__all__ = ['BagError', 'BarrierDomainError', 'ParameterError']


class ParameterError(ValueError):
    """A parameter is unknown, of the wrong type, or breaks a rule; the message names it."""

    def __init__(self, name: str, message: str) -> None:
        super().__init__(f'{name}: {message}')
        self.name = name
        self.reason = message

    def __reduce__(self) -> Tuple[Any, ...]:
        """Pickle as the name and the reason, so that an error in a worker reaches its caller."""
        return type(self), (self.name, self.reason)


class BarrierDomainError(ValueError):
    """The barrier is evaluated where it is undefined (the polar centre, R_G = 0) or on NaN."""


class BagError(ValueError):
    """A bag that cannot be written or read as a fleet run; the message names what is wrong."""
