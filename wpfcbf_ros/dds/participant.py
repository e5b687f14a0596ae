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

"""
The DDS participant a node runs in: the ROS 2 domain, and a loopback-only configuration.

The domain is ``ROS_DOMAIN_ID`` (default 0), as in ROS 2. Without ``--loopback`` Cyclone DDS is
configured as its user configured it (``CYCLONEDDS_URI``) or by its defaults; with it, discovery
and data stay on 127.0.0.1 (unicast peers, no multicast), which tests and single-machine fleets
use.
"""

import os
from typing import Dict, Mapping, Optional

from cyclonedds.domain import Domain, DomainParticipant

__all__ = ['LOOPBACK_CONFIG', 'domain_id', 'open_participant']

#: Loopback-only Cyclone DDS configuration; room for 120 participants on one machine.
LOOPBACK_CONFIG = (
    '<CycloneDDS><Domain Id="any"><General>'
    '<Interfaces><NetworkInterface name="lo"/></Interfaces>'
    '<AllowMulticast>false</AllowMulticast></General>'
    '<Discovery><ParticipantIndex>auto</ParticipantIndex>'
    '<MaxAutoParticipantIndex>120</MaxAutoParticipantIndex>'
    '<Peers><Peer address="127.0.0.1"/></Peers></Discovery></Domain></CycloneDDS>')

# Domains configured in this process, by id; a Domain must outlive its participants.
_domains: Dict[int, Domain] = {}


def domain_id(environ: Optional[Mapping[str, str]] = None) -> int:
    """
    Return the ROS 2 domain of ``ROS_DOMAIN_ID``, 0 when unset.

    Raises
    ------
    ValueError
        ``ROS_DOMAIN_ID`` is not an integer from 0 to 232 (ROS 2's limit with Cyclone DDS).

    """
    text = (os.environ if environ is None else environ).get('ROS_DOMAIN_ID', '').strip()
    if not text:
        return 0
    try:
        value = int(text)
    except ValueError:
        raise ValueError(f'ROS_DOMAIN_ID={text!r}: expected an integer from 0 to 232') from None
    if not 0 <= value <= 232:
        raise ValueError(f'ROS_DOMAIN_ID={value}: expected an integer from 0 to 232')
    return value


def open_participant(loopback: bool = False) -> DomainParticipant:
    """Return a participant in the ROS 2 domain; ``loopback`` keeps it on 127.0.0.1."""
    domain = domain_id()
    if loopback and domain not in _domains:
        _domains[domain] = Domain(domain, LOOPBACK_CONFIG)
    return DomainParticipant(domain)
