"""A question in a modal dialog, in the one tab that asked: the state holds the question (a
prompt, e.g. :class:`app.studio.state.SavePrompt`), and a tab's view keeps a :class:`Dialog`
that follows it, opening the modal when a prompt appears and closing it when the prompt goes
(answered, replaced, or forgotten with its session). The buttons only submit intents.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Sequence

#: One button: its label, its colour (None: the theme's) and what a click does.
Button = tuple[str, str | None, Callable[[Any], None]]


def open_modal(client, title: str, text: str, buttons: Sequence[Button]):
    """A modal in ``client``'s tab with ``text`` (markdown) and ``buttons``; None when the tab
    closed before it could open (then nothing was asked)."""
    gui = client.gui
    try:
        modal = gui.add_modal(title)
        with modal:
            gui.add_markdown(text)
            for label, color, on_click in buttons:
                gui.add_button(label, color=color).on_click(on_click)
    except Exception:  # the tab went away meanwhile
        return None
    return modal


@dataclass
class Dialog:
    """What a view drew: the prompt its open modal shows, and the modal (or None)."""

    prompt: Any = None
    modal: Any = None

    def follow(self, prompt, open_for: Callable[[Any], Any]) -> None:
        """Show ``prompt`` (None: no dialog): close the modal of another prompt, open one for a
        new prompt with ``open_for(prompt)``."""
        if self.prompt is prompt:
            return
        if self.modal is not None:
            try:
                self.modal.close()
            except Exception:  # its tab closed meanwhile
                pass
        self.modal = None if prompt is None else open_for(prompt)
        self.prompt = prompt
