"""The API's documentation is written once (numpydoc, in the Python half or the Rust
docstrings) and checked here against the code: every parameter of every public function and
method documented in its order, ``optional`` exactly where it has a default of None, every
attribute of a result class documented, every example run; and the native module's stub
(``_compactor.pyi``, signatures only; ``mypy.stubtest`` checks it against the module as built)
agrees with the Python functions that wrap it."""

import ast
import dataclasses
import doctest
import inspect
import pathlib
import re

import pytest

import compactor
from compactor import _api

STUB = pathlib.Path(compactor.__file__).with_name("_compactor.pyi")


def sections(doc):
    """A numpydoc docstring's sections: title -> its lines, dedented."""
    lines = inspect.cleandoc(doc or "").splitlines()
    out, current = {"": []}, ""
    for i, line in enumerate(lines):
        if re.fullmatch(r"-{3,}", line.strip()):
            continue
        if line.strip() and i + 1 < len(lines) and re.fullmatch(r"-{3,}", lines[i + 1].strip()):
            current = line.strip()
            out[current] = []
            continue
        out[current].append(line)
    return out


def entries(lines):
    """The `name : type` entries of a Parameters or Attributes section: (name, type)."""
    found = []
    for line in lines:
        m = re.match(r"^(\w+)(?:\s*:\s*(.*))?$", line)
        if m and not line.startswith(" "):
            found.append((m.group(1), m.group(2) or ""))
    return found


def public_callables():
    for name in compactor.__all__:
        obj = getattr(compactor, name)
        if inspect.isclass(obj) and not issubclass(obj, BaseException):
            for attr, member in vars(obj).items():
                if not attr.startswith("_") and callable(member) and not isinstance(member, type):
                    yield f"{name}.{attr}", getattr(obj, attr), True
            if name == "Scenario":
                yield name, obj, False
        elif callable(obj) and not inspect.isclass(obj):
            yield name, obj, False


CALLABLES = sorted(public_callables(), key=lambda c: c[0])


@pytest.mark.parametrize("name, obj, method", CALLABLES, ids=[c[0] for c in CALLABLES])
def test_every_parameter_is_documented_in_order(name, obj, method):
    doc = sections(obj.__doc__)
    params = [p for p in inspect.signature(obj).parameters.values()
              if p.name not in ("self", "cls")]
    documented = entries(doc.get("Parameters", []))
    assert [n for n, _ in documented] == [p.name for p in params], f"{name}: Parameters"
    for (pname, ptype), p in zip(documented, params):
        optional = ptype.endswith(", optional")
        assert optional == (p.default is None), (
            f"{name}: {pname} is {'' if optional else 'not '}documented optional, its default "
            f"is {p.default!r}")
    if name != "Scenario":
        returned = [line for line in doc.get("Returns", []) if line and not line.startswith(" ")]
        assert returned, f"{name}: no Returns section"
    assert doc[""] and doc[""][0].strip(), f"{name}: no summary line"


RESULTS = [getattr(compactor, n) for n in compactor.__all__
           if dataclasses.is_dataclass(getattr(compactor, n))]


@pytest.mark.parametrize("cls", RESULTS, ids=[c.__name__ for c in RESULTS])
def test_every_attribute_of_a_result_is_documented(cls):
    documented = [n for n, _ in entries(sections(cls.__doc__).get("Attributes", []))]
    assert documented == [f.name for f in dataclasses.fields(cls)]


@pytest.mark.parametrize("cls", [compactor.Scenario, compactor.Recording])
def test_every_property_of_a_native_class_is_documented(cls):
    props = [n for n, v in vars(cls).items() if not n.startswith("_") and not callable(v)]
    assert props
    for n in props:
        assert (getattr(cls, n).__doc__ or "").strip(), f"{cls.__name__}.{n}: no docstring"


def stub_functions():
    tree = ast.parse(STUB.read_text())
    return {f.name: f for f in tree.body if isinstance(f, ast.FunctionDef)}


def stub_parameters(f):
    a = f.args
    positional = a.posonlyargs + a.args
    defaults = [None] * (len(positional) - len(a.defaults)) + list(a.defaults)
    out = [(x.arg, "positional", d is not None and ast.unparse(d)) for x, d in zip(positional, defaults)]
    out += [(x.arg, "keyword", d is not None and ast.unparse(d))
            for x, d in zip(a.kwonlyargs, a.kw_defaults)]
    return out


def runtime_parameters(fn):
    kinds = {inspect.Parameter.KEYWORD_ONLY: "keyword"}
    return [(p.name, kinds.get(p.kind, "positional"),
             p.default is not inspect.Parameter.empty and repr(p.default))
            for p in inspect.signature(fn).parameters.values()]


WRAPPED = ["simulate", "classify", "classify_map", "forces", "compare", "fit",
           "synthesize_recording"]


@pytest.mark.parametrize("name", WRAPPED)
def test_the_stub_of_a_wrapped_native_function_agrees_with_its_wrapper(name):
    stub = stub_functions()[name]
    assert stub_parameters(stub) == runtime_parameters(getattr(compactor, name))


def test_the_examples_run():
    for module in (compactor, _api):
        result = doctest.testmod(module, optionflags=doctest.ELLIPSIS)
        assert result.attempted > 0 and result.failed == 0, module.__name__
