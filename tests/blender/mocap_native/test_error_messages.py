"""Readers' errors reach Python whole, even when they quote bytes that are not UTF-8
(module.cpp decodes them with backslash escapes; pybind11's default gave an empty message)."""
import pytest


def test_a_binary_file_is_refused_with_its_bytes_escaped(native, tmp_path):
    path = tmp_path / "photo.bvh"
    path.write_bytes(b"\x89PNG\r\n\x1a\n\xff\xfe")
    with pytest.raises(native.InvalidInput) as ex:
        native.bvh_read(str(path))
    assert str(ex.value).startswith(str(path) + ":1: ") and "\\x89PNG" in str(ex.value), str(ex.value)
    asf = tmp_path / "photo.asf"
    asf.write_bytes(b"\xff\xd8\xff\xe0 JFIF\n")
    with pytest.raises(ValueError, match=r"photo\.asf:1: .*\\xff"):
        native.asf_read(str(asf))
