"""The replay file's codec from Python (visualization_py.cpp): hypothesis round trips of the
integer packing, the quantisation, zlib and base64, each also checked against Python's own
zlib and base64 (the browser page decodes the same bytes); refusals named."""

import base64
import zlib

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import dac

codec = dac.replay_codec
# Steps between neighbours (3 of them over a stride of 3) below 2^31, as the codec holds.
steps = st.integers(min_value=-(2**29), max_value=2**29)


@settings(max_examples=200, deadline=None)
@given(start=steps, deltas=st.lists(steps, max_size=200), stride=st.integers(1, 3))
def test_integers_round_trip(start, deltas, stride):
    q = [int(v) for v in np.cumsum([start] + deltas)]
    payload = codec.ReplayPayload()
    first = payload.Add("pad", [7, 7, 7], 1.0)  # the array under test comes after another
    index = payload.Add("q", q, 1.0, stride)
    arrays = payload.arrays()
    assert arrays[first].count == 3 and arrays[index].count == len(q)
    assert codec.DecodeIntegers(arrays[index], payload.bytes()) == q
    assert codec.DecodeIntegers(arrays[first], payload.bytes()) == [7, 7, 7]


@settings(max_examples=200, deadline=None)
@given(values=st.lists(st.floats(min_value=-100.0, max_value=100.0, allow_nan=False), max_size=100),
       scale=st.sampled_from([1e3, 1e4, 1e6]))
def test_values_within_half_a_step(values, scale):
    payload = codec.ReplayPayload()
    index = payload.AddValues("v", values, scale)
    decoded = codec.DecodeValues(payload.arrays()[index], payload.bytes())
    assert len(decoded) == len(values)
    np.testing.assert_allclose(decoded, values, rtol=0, atol=0.5 / scale * (1 + 1e-9))
    assert decoded == codec.DequantizeValues(codec.QuantizeValues("v", values, scale), scale)


@settings(max_examples=200, deadline=None)
@given(data=st.binary(max_size=4096))
def test_zlib_and_base64_agree_with_pythons(data):
    deflated = codec.Deflate(data)
    assert zlib.decompress(deflated) == data
    assert codec.Inflate(zlib.compress(data)) == data
    assert codec.Inflate(deflated) == data
    text = codec.Base64Encode(data)
    assert text == base64.b64encode(data).decode()
    assert codec.Base64Decode(text) == data


def test_refusals_name_the_field():
    with pytest.raises(ValueError, match=r"f\[0\] is not finite"):
        codec.QuantizeValues("f", [float("nan")], 1.0)
    with pytest.raises(ValueError, match=r"x\[1\] jumps by"):
        codec.ReplayPayload().Add("x", [0, 2**31], 1.0)
    with pytest.raises(ValueError, match="not a whole zlib stream"):
        codec.Inflate(b"garbage")
