"""Shell completion of the ``hipstudy`` command: verbs, options, config groups, keys.

``hipstudy completion bash`` prints a script whose completion function asks
``hipstudy completion --line "$LINE"`` for the candidates of the word under the cursor, so
the config groups, options, keys and studies (including ``--config-dir`` ones) are always
current. zsh uses the same function through ``bashcompinit``.
"""

from __future__ import annotations

import argparse

WORD_BREAKS = "=:"
"""Characters of bash's COMP_WORDBREAKS that occur in hipstudy words (``key=value``)."""

BASH = r"""# hipstudy completion (bash); eval "$(hipstudy completion bash)" in ~/.bashrc
_hipstudy_complete() {
    local IFS=$'\n'
    COMPREPLY=($(hipstudy completion --line "${COMP_LINE:0:COMP_POINT}" 2>/dev/null))
    if [[ ${#COMPREPLY[@]} -gt 0 && "${COMPREPLY[*]}" =~ [=.]($|$'\n') ]]; then
        type compopt &>/dev/null && compopt -o nospace 2>/dev/null
    fi
}
complete -o default -F _hipstudy_complete hipstudy
"""
ZSH = ("# hipstudy completion (zsh); eval \"$(hipstudy completion zsh)\" in ~/.zshrc\n"
       "autoload -U +X bashcompinit && bashcompinit\n"
       + BASH.split("\n", 1)[1])


def script(shell: str) -> str:
    """The completion script of ``shell`` (``bash`` or ``zsh``)."""
    return ZSH if shell == "zsh" else BASH


def _options(parser: argparse.ArgumentParser) -> list[str]:
    return sorted(o for a in parser._actions for o in a.option_strings  # noqa: SLF001
                  if a.help != argparse.SUPPRESS and o.startswith("--"))


def verbs(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    """The parser's verbs (``run``, ``status``, ...) and their parsers."""
    for action in parser._actions:  # noqa: SLF001
        if isinstance(action, argparse._SubParsersAction):  # noqa: SLF001
            return dict(action.choices)
    return {}


def _run_words(word: str, previous: list[str]) -> list[str]:
    from hipstudy.config.compose import add_user_config_dir, config_groups, known_keys
    from hipstudy.errors import HipstudyError
    from hipstudy.study.definition import available_studies

    try:
        for i, item in enumerate(previous[:-1]):
            if item == "--config-dir":
                add_user_config_dir(previous[i + 1])
        if previous and previous[-1] == "--study":
            return available_studies()
        groups = config_groups()
        key, sep, value = word.lstrip("+~").partition("=")
        if sep and key in groups:
            done = value.rpartition(",")[0]
            head = word[: len(word) - len(value)] + (done + "," if done else "")
            return [head + option for option in groups[key]]
        if sep:
            return []
        return [f"{g}=" for g in groups] + [f"{k}=" for k in known_keys()]
    except HipstudyError:
        return []


def candidates(line: str, parser: argparse.ArgumentParser) -> list[str]:
    """Completions of the last word of ``line`` (the command line up to the cursor).

    As bash splits words at ``=`` and ``:``, each candidate is given from the character
    after the current word's last such break.
    """
    words = line.split()
    word = "" if not words or line[-1:].isspace() else words.pop()
    previous = words[1:]
    by_verb = verbs(parser)
    verb = next((w for w in previous if w in by_verb), None)
    if verb is None:
        found = [*by_verb, "--help"]
    elif previous[-1:] == ["--cfg"]:
        found = ["job", "all"]
    elif previous[-1:] in (["--config-dir"], ["--out"], ["--compare"]):
        found = []
    elif word.startswith("-"):
        found = ["--help", *_options(by_verb[verb])]
    elif verb == "completion":
        found = ["bash", "zsh"]
    elif verb == "run":
        found = _run_words(word, previous)
    else:
        found = []    # stores and files: the shell's own file completion
    found = [c for c in found if c.startswith(word)]
    cut = max(word.rfind(c) for c in WORD_BREAKS) + 1
    return sorted(dict.fromkeys(c[cut:] for c in found))


__all__ = ["candidates", "script"]
