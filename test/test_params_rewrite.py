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

"""A parameter file rewritten with changed values stays a complete, valid parameter file."""

import pytest
import yaml

from wpfcbf_ros.errors import ParameterError
from wpfcbf_ros.params.rewrite import rewrite_parameter_text
from wpfcbf_ros.params.yaml_file import parse_parameter_text

TEXT = """\
/**:
  ros__parameters:
    barrier.sigma1: 0.7   # a comment
    barrier:
      sigma2: 0.2
    arena.bounds: [-1.6, 1.6, -1.0, 1.0]
/supervisor:
  ros__parameters:
    eps1: 3.0
    barrier.sigma1: 0.7
"""


def test_every_block_that_writes_a_value_gets_the_new_one():
    text = rewrite_parameter_text(TEXT, {'barrier.sigma1': 1.155, 'barrier.sigma2': 0.33,
                                         'eps1': 1.349, 'arena.bounds': (-1.7, 1.7, -1.4, 1.0)},
                                  'made by a test', 'test.yaml')
    blocks = parse_parameter_text(text, 'rewritten')
    assert blocks == {'/**': {'barrier.sigma1': 1.155, 'barrier.sigma2': 0.33,
                              'arena.bounds': [-1.7, 1.7, -1.4, 1.0]},
                      '/supervisor': {'eps1': 1.349, 'barrier.sigma1': 1.155}}
    assert yaml.safe_load(text)['/**']['ros__parameters']['barrier'] == {'sigma2': 0.33}
    assert text.startswith('# made by a test\n')
    assert 'arena.bounds: [-1.7, 1.7, -1.4, 1.0]' in text


def test_a_value_no_block_writes_goes_to_every_node():
    text = rewrite_parameter_text('/supervisor:\n  ros__parameters:\n    eps1: 3.0\n',
                                  {'barrier.kappa': 0.5}, 'h', 'test.yaml')
    assert parse_parameter_text(text, 'x') == {'/supervisor': {'eps1': 3.0},
                                               '/**': {'barrier.kappa': 0.5}}


def test_floats_keep_their_decimal_point():
    text = rewrite_parameter_text(TEXT, {'eps1': 2.0}, 'h', 'test.yaml')
    assert 'eps1: 2.0' in text


@pytest.mark.parametrize('bad', ['[1, 2]', '/**: 3', '/**:\n  params: {}\n', 'a: [1,\n'])
def test_a_file_that_is_not_a_parameter_file_is_rejected(bad):
    with pytest.raises(ParameterError, match='test.yaml'):
        rewrite_parameter_text(bad, {'eps1': 1.0}, 'h', 'test.yaml')
