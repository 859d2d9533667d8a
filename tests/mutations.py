"""The byte mutations of the reader fuzz tests (test_reader_fuzz, test_ros_fuzz): a few
cuts, duplications, bit flips, deletions and, where tokens are given, insertions of
format fragments into a valid file."""

from hypothesis import strategies as st


@st.composite
def mutated(draw, data: bytes, tokens=(), max_edits: int = 3) -> bytes:
    """``data`` after 1 to ``max_edits`` random edits (insertions drawn from ``tokens``)."""
    kinds = ["cut", "duplicate", "flip", "delete"] + (["insert"] if tokens else [])
    out = bytearray(data)
    for _ in range(draw(st.integers(1, max_edits))):
        kind = draw(st.sampled_from(kinds))
        i = draw(st.integers(0, max(0, len(out) - 1)))
        if kind == "cut":
            out = out[:i]
        elif kind == "duplicate":
            j = draw(st.integers(i, min(len(out), i + 200)))
            out = out[:j] + out[i:j] + out[j:]
        elif kind == "flip" and out:
            out[i] ^= 1 << draw(st.integers(0, 7))
        elif kind == "delete" and out:
            out = out[:i] + out[i + 1:]
        elif kind == "insert":
            out = out[:i] + draw(st.sampled_from(list(tokens))) + out[i:]
    return bytes(out)
