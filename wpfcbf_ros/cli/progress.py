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

"""The progress bar of the long commands (campaign, sweep, bench): tqdm on stderr."""

import sys
from typing import Any, Optional

from tqdm import tqdm

__all__ = ['progress_bar']


def progress_bar(total: Optional[int], desc: str, unit: str, **kwargs: Any) -> tqdm:
    """
    Return a tqdm bar on stderr with rate and ETA, silent when stderr is not a terminal.

    ``total`` may be None when it is not known yet (set ``bar.total`` later).

    Extra keyword arguments go to :class:`tqdm.tqdm`.
    """
    return tqdm(total=total, desc=desc, unit=unit, file=sys.stderr,
                disable=not sys.stderr.isatty(), dynamic_ncols=True, **kwargs)
