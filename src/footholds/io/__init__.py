"""File formats at the edge of the library: the JSON problem and result format (the public
contract, :mod:`.problems`), terrain files (:mod:`.terrain`) and safe writing (:mod:`.files`)."""

from .files import check_writable, json_safe, json_text, write_bytes_atomic, write_json_atomic
from .problems import (
    load_problems,
    problem_from_dict,
    problem_to_dict,
    problems_from_data,
    read_json,
)

__all__ = [
    "check_writable",
    "json_safe",
    "json_text",
    "load_problems",
    "problem_from_dict",
    "problem_to_dict",
    "problems_from_data",
    "read_json",
    "write_bytes_atomic",
    "write_json_atomic",
]
