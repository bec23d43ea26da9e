"""Tests of roska.llm.prompts: templates, strict slots, and the rendered conversations."""

import pytest

from roska.llm import prompts
from roska.llm.prompts import (
    TEMPLATES,
    PromptError,
    design_request,
    error_feedback_messages,
    feedback_messages,
    initial_messages,
    load_template,
    render,
    template_slots,
)

EXPECTED_INITIAL_USER = """\
Task: Make the cube spin

The environment's source code follows. Every attribute listed there as self.<name> is a \
quantity your reward function may take as an input, under the same name:

```python
self.cube_angvel  # [N, 3]
```

Write the reward function compute_reward for this task."""


def _records(n):
    return [
        {
            "epoch": i,
            "task_score": 0.01 * i,
            "episode_length": 100.0 + i,
            "terms": {"spin": 0.5 + 0.001 * i, "effort": -0.1},
        }
        for i in range(n)
    ]


def test_default_dir_is_repo_prompts():
    d = prompts.default_prompts_dir()
    assert d.name == "prompts" and (d.parent / "roska" / "llm" / "prompts.py").is_file()
    for name in TEMPLATES:
        assert (d / f"{name}.txt").is_file()


@pytest.mark.parametrize("name", TEMPLATES)
def test_every_template_renders(name):
    slots = {s: f"<{s}>" for s in template_slots(load_template(name))}
    text = render(name, **slots)
    assert text.strip()
    assert "$" not in text
    for s in slots:
        assert f"<{s}>" in text


def test_missing_slot_is_named():
    with pytest.raises(PromptError, match="env_source"):
        render("initial_user", task_description="x")


def test_unknown_slot_is_named():
    with pytest.raises(PromptError, match="bogus"):
        render("initial_user", task_description="x", env_source="y", bogus=1)
    with pytest.raises(PromptError, match="unknown"):
        render("code_output_tips", extra="z")


def test_missing_template_and_custom_dir(tmp_path):
    with pytest.raises(PromptError, match="nope"):
        load_template("nope")
    (tmp_path / "hello.txt").write_text("Hi $who, that costs $$5 ${what}.\n")
    assert template_slots(load_template("hello", tmp_path)) == ["who", "what"]
    assert render("hello", tmp_path, who="Ann", what="now") == "Hi Ann, that costs $5 now."
    (tmp_path / "bad.txt").write_text("price: $ 5\n")
    with pytest.raises(PromptError, match="malformed"):
        render("bad", tmp_path)


def test_slot_values_are_not_rescanned():
    text = render("initial_user", task_description="costs $money", env_source="x = '${y}'")
    assert "costs $money" in text and "x = '${y}'" in text


def test_initial_user_expected_text():
    text = render(
        "initial_user",
        task_description="Make the cube spin",
        env_source="self.cube_angvel  # [N, 3]\n",
    )
    assert text == EXPECTED_INITIAL_USER


def test_initial_messages_carry_the_instructions():
    msgs = initial_messages("Make the cube spin", "self.cube_angvel  # [N, 3]")
    assert [m["role"] for m in msgs] == ["system", "user"]
    system = msgs[0]["content"]
    for phrase in (
        "reward engineer",
        "torch.jit.script",
        "TorchScript",
        "same device",
        "the total reward",
        "dictionary",
        "torch.exp(-distance / distance_temperature)",
        "named constant",
        "annotated float",
        "self.<name>",
        "```python ... ```",
    ):
        assert phrase in system, phrase
    assert msgs[1]["content"] == EXPECTED_INITIAL_USER


def test_feedback_prompt_contains_code_and_points():
    code = "def compute_reward(cube_angvel: torch.Tensor):\n    return cube_angvel[:, 2], {}\n"
    msgs = feedback_messages("Make the cube spin", "self.cube_angvel", code, _records(300))
    assert [m["role"] for m in msgs] == ["system", "user", "user"]
    fb = msgs[2]["content"]
    assert code.strip() in fb
    assert "Measurement of the best-performed policy" in fb
    assert "for 300 epochs" in fb and "at 10 evenly spaced epochs" in fb
    assert "epochs 0, 33, 66, 100, 133, 166, 199, 233, 266, 299" in fb
    lines = [ln for ln in fb.splitlines() if ", Max: " in ln]
    assert [ln.split(":")[0] for ln in lines] == ["spin", "effort", "task_score", "episode_length"]
    assert all(ln.count("'") == 20 for ln in lines)
    for tip in ("near zero", "temperature", "drop the component", "rescale"):
        assert tip in fb


def test_feedback_prompt_fixed_size():
    code = "def compute_reward(x: torch.Tensor):\n    return x, {}\n"
    short = feedback_messages("t", "s", code, _records(7))[2]["content"]
    long = feedback_messages("t", "s", code, _records(5000))[2]["content"]
    assert len(short.splitlines()) == len(long.splitlines())
    assert "at 7 evenly spaced epochs" in short and "at 10 evenly spaced epochs" in long


def test_error_feedback_prompt():
    msgs = error_feedback_messages("t", "s", "def f(:\n", "SyntaxError: invalid syntax (line 1)")
    text = msgs[-1]["content"]
    assert "```python\ndef f(:\n```" in text
    assert "SyntaxError: invalid syntax (line 1)" in text
    assert "could not be used" in text and "compute_reward" in text


def test_design_request_builds_the_right_conversation(tasks):
    task = tasks["ant"]
    first = design_request(task, n=6, seed=3)
    assert first.n == 6 and first.seed == 3 and len(first.messages) == 2
    assert task.description in first.messages[1]["content"]
    assert "self.potentials" in first.messages[1]["content"]
    assert first.context.task_name == "ant" and first.context.feedback is None
    assert set(first.context.reward_state_spec) == set(task.reward_state_spec)

    fb = design_request(task, 6, best_code="x = 1", records=_records(20), round_index=2)
    assert len(fb.messages) == 3 and "x = 1" in fb.messages[2]["content"]
    assert fb.context.round_index == 2 and fb.context.feedback.num_epochs == 20

    err = design_request(task, 6, error_feedback="boom", failed_code="y = 2")
    assert "boom" in err.messages[2]["content"] and err.context.error_feedback == "boom"
    with pytest.raises(ValueError, match="both"):
        design_request(task, 6, best_code="x = 1")
