"""What a reward may call: the allowlist, as tables.

A reward is pure tensor arithmetic over the task's state. Everything it may name is listed
here, by dotted path (``torch.exp``, ``torch.nn.functional.normalize``, ``math.pi``) or, for what
it calls on a value (a tensor, a dict of terms, a list), by attribute name (``x.clamp``,
``terms.items``). Anything not listed is refused by :mod:`roska.reward.checks`, with the line.
What is left out is left out *by construction*, not by a denylist that must foresee every escape:

* in-place operations (every ``name_``: ``add_``, ``clamp_``, ``copy_``) and ``out=``: a reward
  computes new tensors, it does not write into existing ones;
* allocation of uninitialised memory (``empty*``, ``new_empty``), raw storage, pointers,
  strides and sparse tensors (unchecked indices);
* randomness (``rand*``, ``normal``, ``bernoulli``, ``multinomial``...): a reward would advance
  the global RNG that the policy's sampling uses;
* files, processes, the network, devices, threads (``save``, ``load``, ``hub``, ``cuda``,
  ``distributed``, ``fork``), native code and compiler internals (``ops``, ``classes``, ``_C``,
  ``library``, ``jit``, ``fx``), and every setter of global state (``set_*``, ``manual_seed``,
  ``set_grad_enabled``, ``use_deterministic_algorithms``, ``autograd``).

The compiled function is checked a second time, by what it does rather than what it says: every
operation of its TorchScript graph (helpers and library functions inlined) must be in
:data:`GRAPH_OPS`, which is derived from the same tables plus the few operations that Python's
syntax compiles to (indexing, ``+=``, dict and list construction). A name that reached the
compiler by any other route than the checked text would fail there.

The lists cover what LLM-written rewards of the Eureka/ROSKA kind use (the published GPT-4o
rewards call ``exp``, ``norm``, ``abs``, ``sum``, ``clamp``, ``tensor``, ``expand_as``), what the
offline designer writes, and the rest of the elementwise, reduction, shape and comparison API
around them. To allow more, add the name here: both checks follow.
"""

from __future__ import annotations

from types import MappingProxyType

#: modules a reward may import or name (``import torch.nn.functional as F``)
MODULES: frozenset[str] = frozenset(
    {"torch", "math", "typing", "torch.nn", "torch.nn.functional", "torch.linalg", "torch.special",
     "torch.jit"}
)

#: modules that may only be passed through on the way to an allowed name (``torch.nn`` to reach
#: ``torch.nn.functional``, ``torch.jit`` to reach ``torch.jit.annotate``)
PASS_THROUGH: frozenset[str] = frozenset({"torch.nn", "torch.jit"})

_TORCH_FUNCTIONS = """
abs absolute acos arccos acosh arccosh asin arcsin asinh arcsinh atan arctan atan2 arctan2 atanh
arctanh add sub subtract mul multiply div divide true_divide floor_divide remainder fmod pow
float_power sqrt rsqrt square exp exp2 expm1 log log1p log2 log10 logaddexp sin cos tan sinh cosh
tanh sigmoid sign sgn signbit neg negative reciprocal clamp clip clamp_min clamp_max floor ceil
round trunc frac lerp hypot maximum minimum fmax fmin max min amax amin aminmax argmax argmin sum
nansum mean nanmean prod std var std_mean var_mean median norm dist cumsum cumprod logsumexp
softmax log_softmax all any where isnan isinf isfinite isclose allclose nan_to_num eq ne lt le gt
ge greater greater_equal less less_equal equal logical_and logical_or logical_not logical_xor
bitwise_and bitwise_or bitwise_not bitwise_xor zeros ones full zeros_like ones_like full_like
tensor as_tensor scalar_tensor arange linspace eye stack cat concat concatenate hstack vstack
unsqueeze squeeze reshape flatten unflatten transpose swapaxes permute t movedim broadcast_to
index_select gather scatter scatter_add index_add masked_fill masked_select narrow select split
chunk unbind flip roll sort topk argsort matmul mm bmm mv dot vdot inner einsum cross outer
tensordot kron diag diagonal tril triu cdist diff relu cosine_similarity pairwise_distance
heaviside count_nonzero numel clone detach deg2rad rad2deg logit erf erfc sinc xlogy tile
repeat_interleave atleast_1d atleast_2d cummax cummin trapezoid addcmul addcdiv is_tensor
is_floating_point
"""

#: values of torch a reward may name: dtypes, constants, the tensor type
_TORCH_VALUES = """
Tensor float float32 float64 double half float16 bfloat16 int int8 int16 int32 int64 long short
uint8 bool pi e inf nan
"""

_FUNCTIONAL = """
relu relu6 elu selu celu leaky_relu gelu silu mish softplus softsign tanhshrink hardtanh
hardsigmoid hardswish logsigmoid sigmoid tanh normalize cosine_similarity pairwise_distance
softmax log_softmax softmin mse_loss l1_loss smooth_l1_loss huber_loss
"""

_LINALG = "norm vector_norm matrix_norm cross vecdot det"

_SPECIAL = "expit logit erf erfc sinc log1p expm1 exp2 xlogy softmax log_softmax"

_MATH = """
acos acosh asin asinh atan atan2 atanh ceil copysign cos cosh degrees e erf erfc exp expm1 fabs
floor fmod gamma hypot inf isfinite isinf isnan lgamma log log10 log1p log2 nan pi pow radians
remainder sin sinh sqrt tan tanh tau trunc
"""

_TYPING = "Tuple Dict List Optional"


def _paths(prefix: str, names: str) -> frozenset[str]:
    return frozenset(f"{prefix}.{n}" for n in names.split())


#: every dotted path a reward may name (besides the modules)
PATHS: frozenset[str] = (
    _paths("torch", _TORCH_FUNCTIONS)
    | _paths("torch", _TORCH_VALUES)
    | _paths("torch.nn.functional", _FUNCTIONAL)
    | _paths("torch.linalg", _LINALG)
    | _paths("torch.special", _SPECIAL)
    | _paths("math", _MATH)
    | _paths("typing", _TYPING)
    | {"torch.jit.annotate"}
)

#: attributes a reward may read or call on a value (a tensor, a dict, a list, a named tuple of
#: ``max``/``min``/``sort``/``topk``): out-of-place tensor methods and properties, container
#: methods
ATTRIBUTES: frozenset[str] = frozenset(
    """
abs acos asin atan atan2 acosh asinh atanh add sub mul div pow sqrt rsqrt square exp exp2 expm1
log log1p log2 log10 sin cos tan sinh cosh tanh sigmoid sign sgn neg reciprocal clamp clamp_min
clamp_max clip floor ceil round trunc frac lerp hypot maximum minimum fmax fmin fmod remainder max
min amax amin argmax argmin sum nansum mean nanmean prod std var median norm dist cumsum cumprod
logsumexp softmax log_softmax all any isnan isinf isfinite nan_to_num eq ne lt le gt ge
logical_and logical_or logical_not logical_xor float double half bfloat16 bool int long short to
type_as view view_as reshape reshape_as expand expand_as repeat repeat_interleave unsqueeze
squeeze flatten unflatten permute transpose swapaxes movedim t T mT contiguous clone detach size
dim ndim shape dtype device numel item tolist index_select gather scatter scatter_add index_add
masked_fill narrow select split chunk unbind flip roll sort topk argsort matmul mm bmm mv dot
cross outer diag diagonal tril triu diff heaviside count_nonzero new_zeros new_ones new_full
new_tensor is_floating_point stride deg2rad rad2deg logit erf erfc where tile addcmul addcdiv
values indices items keys get append extend insert pop copy
""".split()
)

#: Python builtins a reward may call (TorchScript compiles each to a pure operation)
BUILTINS: frozenset[str] = frozenset(
    "abs all any bool dict divmod enumerate float int isinstance len list max min pow range "
    "round sorted str sum tuple zip".split()
)

#: types a parameter or return annotation may name
TYPES: frozenset[str] = frozenset(
    {"torch.Tensor", "typing.Tuple", "typing.Dict", "typing.List", "typing.Optional", "float",
     "int", "bool", "str", "tuple", "dict", "list", "None"}
)

#: keyword arguments refused in every call: ``out=`` writes into an existing tensor,
#: ``generator=`` is randomness
KEYWORDS: frozenset[str] = frozenset({"out", "generator"})

#: why a well-known name is not on the list (the feedback says so instead of "not allowed")
REASONS: MappingProxyType[str, str] = MappingProxyType(
    {
        "empty": "it allocates uninitialised memory: use torch.zeros",
        "empty_like": "it allocates uninitialised memory: use torch.zeros_like",
        "new_empty": "it allocates uninitialised memory: use x.new_zeros",
        "empty_strided": "it allocates uninitialised memory with any strides",
        "new_empty_strided": "it allocates uninitialised memory with any strides",
        "as_strided": "it views memory with any sizes, strides and offset, unchecked (out of "
        "bounds)",
        "set_": "it points a tensor at other memory, unchecked (out of bounds)",
        "storage": "it reaches a tensor's raw memory",
        "untyped_storage": "it reaches a tensor's raw memory",
        "data_ptr": "it reaches a tensor's raw memory",
        "data": "it is the tensor's memory outside autograd: compute a new tensor instead",
        "as_strided_scatter": "it views memory with any sizes, strides and offset, unchecked "
        "(out of bounds)",
        "resize_": "it resizes a tensor's memory in place: new elements are uninitialised memory",
        "resize_as_": "it resizes a tensor's memory in place: new elements are uninitialised "
        "memory",
        "segment_reduce": "with unsafe=True it skips the checks of its lengths and offsets, "
        "which can then read out of bounds",
        "hspmm": "sparse tensors are built without checking their indices (out of bounds)",
        "to_dlpack": "it reaches a tensor's raw memory",
        "share_memory_": "it reaches a tensor's raw memory (shared memory)",
        "from_file": "it reaches a file's raw memory",
        "frombuffer": "it reaches an outside buffer's raw memory",
        "from_dlpack": "it reaches an outside buffer's raw memory",
        "rand": "randomness: a reward would advance the RNG the policy samples with",
        "rand_like": "randomness: a reward would advance the RNG the policy samples with",
        "randn": "randomness: a reward would advance the RNG the policy samples with",
        "randn_like": "randomness: a reward would advance the RNG the policy samples with",
        "randint": "randomness: a reward would advance the RNG the policy samples with",
        "randperm": "randomness: a reward would advance the RNG the policy samples with",
        "normal": "randomness: a reward would advance the RNG the policy samples with",
        "bernoulli": "randomness: a reward would advance the RNG the policy samples with",
        "multinomial": "randomness: a reward would advance the RNG the policy samples with",
        "manual_seed": "it sets global state (the RNG seed)",
        "seed": "it sets global state (the RNG seed)",
        "set_grad_enabled": "it sets global state (grad mode)",
        "no_grad": "it sets global state (grad mode)",
        "enable_grad": "it sets global state (grad mode)",
        "save": "it writes files",
        "load": "it reads files",
        "ops": "it reaches native operators outside the allowlist",
        "classes": "it reaches native classes",
        "library": "it registers native code",
        "hub": "it downloads and runs code",
        "cuda": "it reaches devices",
        "distributed": "it reaches processes and the network",
        "multiprocessing": "it reaches processes",
        "fork": "it starts asynchronous tasks",
        "autograd": "it reaches autograd's global state",
    }
)


def _graph_ops() -> frozenset[str]:
    names = {p.rsplit(".", 1)[1] for p in PATHS if not p.startswith(("typing.", "math."))}
    names |= {n for n in ATTRIBUTES if n not in ("T", "mT", "shape", "ndim")}
    names |= {f"linalg_{n}" for n in _LINALG.split()}
    names |= {f"special_{n}" for n in _SPECIAL.split()}
    # in-place forms too: library functions (F.normalize...) use them on their own temporaries;
    # reward code cannot name them (ATTRIBUTES has none)
    return frozenset(f"aten::{n}{u}" for n in names for u in ("", "_")) | _LOWERED


#: operations the language and the allowed functions compile to, beyond their own names:
#: indexing and slicing, ``x += y`` (TorchScript compiles augmented assignment of a tensor to
#: the in-place op), ``x[i] = y``, conversions, comparisons of scalars, containers, control flow
_LOWERED: frozenset[str] = frozenset(
    {
        # indexing, slicing, assignment into a tensor the reward made
        "aten::__getitem__", "aten::slice", "aten::select", "aten::index", "aten::index_put_",
        "aten::copy_", "aten::fill_", "aten::_set_item", "aten::__contains__",
        # augmented assignment of tensors
        "aten::add_", "aten::sub_", "aten::mul_", "aten::div_",
        # arithmetic and comparison of scalars and tensors written as operators
        "aten::rsub", "aten::__and__", "aten::__or__", "aten::__xor__", "aten::__not__",
        "aten::__is__", "aten::__isnot__", "aten::__invert__", "aten::bitwise_not",
        "aten::floordiv", "aten::neg", "aten::Bool", "aten::Int", "aten::Float",
        "aten::ScalarImplicit", "aten::IntImplicit", "aten::FloatImplicit", "aten::len",
        "aten::format", "aten::str", "aten::list", "aten::dict", "aten::values", "aten::keys",
        "aten::items", "aten::pow", "aten::linalg_vector_norm", "aten::frobenius_norm",
        "aten::dim", "aten::size", "aten::numel", "aten::is_floating_point", "aten::sym_size",
        "aten::warn", "aten::dtype", "aten::device", "aten::layout", "aten::__range_length",
        "aten::__derive_index", "aten::cos", "aten::sin", "aten::acos", "aten::floor",
        "aten::ceil", "aten::sqrt", "aten::log", "aten::exp", "aten::fabs", "aten::degrees",
        "aten::radians", "aten::isnan", "aten::isinf", "aten::isfinite", "aten::copysign",
        "aten::remainder", "aten::gamma", "aten::lgamma", "aten::mathremainder",
        "aten::_to_copy", "aten::expand", "aten::clamp_min", "aten::div", "aten::softplus",
        "aten::leaky_relu", "aten::hardtanh", "aten::elu", "aten::gelu", "aten::silu",
        "aten::mish", "aten::log_sigmoid", "aten::hardsigmoid", "aten::hardswish", "aten::celu",
        "aten::selu", "aten::relu6", "aten::softsign", "aten::tanhshrink", "aten::huber_loss",
        "aten::smooth_l1_loss", "aten::mse_loss", "aten::l1_loss", "aten::broadcast_tensors",
        "aten::cosine_similarity", "aten::pairwise_distance", "aten::norm",
        # containers and control flow
        "prim::Constant", "prim::ListConstruct", "prim::ListUnpack", "prim::TupleConstruct",
        "prim::TupleUnpack", "prim::TupleIndex", "prim::DictConstruct", "prim::If",
        "prim::Loop", "prim::unchecked_cast", "prim::isinstance", "prim::RaiseException",
        "prim::Uninitialized", "prim::NumToTensor", "prim::dtype", "prim::device",
        "prim::layout", "prim::min", "prim::max", "prim::abs", "prim::shape",
        "prim::is_cuda", "prim::requires_grad", "prim::type", "prim::AutogradZero", "prim::BroadcastSizes", "prim::ConstantChunk",
        "prim::VarConcat", "prim::VarStack", "prim::EnumValue", "prim::rangelist",
    }
)

#: every operation the compiled graph of an accepted reward may contain
GRAPH_OPS: frozenset[str] = _graph_ops()

__all__ = [
    "ATTRIBUTES",
    "BUILTINS",
    "GRAPH_OPS",
    "KEYWORDS",
    "MODULES",
    "PASS_THROUGH",
    "PATHS",
    "REASONS",
    "TYPES",
]
