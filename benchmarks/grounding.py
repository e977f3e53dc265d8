"""Grounding by meaning: synonym grounding, paraphrase reuse, and the embedder's cost.

(a) Synonym grounding: noun phrases the lexicon (``ontology.CATEGORY_SYNONYMS``) does not hold,
    each with the kinds that count as right, grounded with :func:`ground_kind`; plus phrases
    that name no kind, which must stay ungrounded. Phrases the lexicon has learnt since (the
    ontology grows) or whose kinds do not exist are left out and counted.
(b) Paraphrase reuse: instruction pairs, paraphrases and near misses ("the blue bin" / "the red
    bin"); a pair is reused when :func:`choose_paraphrase` picks the stored instruction, as
    :meth:`ExperienceStore.lookup` does. Precision and recall per way of matching, and the
    store itself round-tripped with the embedding grounder.
(c) The embedder: load time, warm time per phrase (one at a time and in batches).

    PYTHONPATH=src python benchmarks/grounding.py

Without the ``embed`` extra only the lexical rows are printed.
"""

from __future__ import annotations

import statistics
import tempfile
import time
from pathlib import Path

from brainnav import ontology
from brainnav.grounding import Grounder, ground_kind, lexical_grounder, minilm
from brainnav.memory import ExperienceStore
from brainnav.memory.experience import PARAPHRASE_MIN_SCORE
from brainnav.memory.paraphrase import choose_paraphrase
from brainnav.types import Pose

#: phrase -> kinds that count as right (the first is the one meant; kinds the world branch adds
#: are named too, and a phrase counts only when one of its kinds exists).
SYNONYMS: dict[str, tuple[str, ...]] = {
    "recliner": ("chair", "sofa"), "barstool": ("chair",), "deckchair": ("chair",),
    "workstation": ("table",), "worktop": ("table",), "dining surface": ("table",),
    "garbage receptacle": ("trash_can",), "waste receptacle": ("trash_can",),
    "refuse container": ("trash_can",), "rubbish container": ("trash_can",),
    "wastepaper basket": ("trash_can",), "dumpster": ("trash_can",),
    "fern": ("plant", "tall_plant"), "ficus": ("plant", "tall_plant", "potted_tree"),
    "succulent": ("plant", "cactus"), "shrub": ("plant",), "bonsai": ("plant", "potted_tree"),
    "foliage": ("plant",), "planter": ("flowerpot", "plant"), "bouquet": ("flowerpot",),
    "tulips": ("flowerpot", "plant"), "roses": ("flowerpot", "plant"),
    "dresser": ("cabinet",), "chest of drawers": ("cabinet",), "sideboard": ("cabinet",),
    "closet": ("cabinet",), "armoire": ("cabinet",), "storage unit": ("cabinet",),
    "packing case": ("box",), "cardboard container": ("box",), "shoebox": ("box",),
    "windowpane": ("window",), "skylight": ("window",), "glass pane": ("window",),
    "entryway": ("door",), "doorframe": ("door",), "front entry": ("door",),
    "stair": ("staircase",), "spiral stair": ("staircase",),
    "gentleman": ("person",), "child": ("person",), "visitor": ("person",),
    "colleague": ("person",), "student": ("person",), "stranger": ("person",),
    "book rack": ("bookshelf",), "magazine rack": ("bookshelf",), "bookstand": ("bookshelf",),
    "satchel": ("backpack",), "handbag": ("backpack",), "briefcase": ("backpack", "suitcase"),
    "duffel": ("backpack", "suitcase"), "daypack": ("backpack",),
    "loveseat": ("sofa",), "divan": ("sofa",), "futon": ("sofa", "bed"), "chesterfield": ("sofa",),
    "chalkboard": ("whiteboard",), "flipchart": ("whiteboard",),
    "dry erase panel": ("whiteboard",),
    # kinds the world branch adds (counted once they exist)
    "refrigerator": ("fridge",), "icebox": ("fridge",), "photocopier": ("copier", "printer"),
    "television": ("tv",), "telly": ("tv",), "faucet": ("sink",), "washbasin": ("sink",),
    "timepiece": ("clock",), "bike": ("bicycle",), "piano keyboard": ("piano",),
    "extinguisher": ("fire_extinguisher",), "heater": ("radiator",),
    "computer screen": ("monitor",), "notebook computer": ("laptop",),
    "water cooler": ("water_dispenser",), "hat stand": ("coat_rack",),
}
#: Phrases that name no kind (parts of a building, fixtures no scene draws).
NO_KIND: tuple[str, ...] = (
    "hallway", "corridor", "room", "ceiling", "floor tiles", "air vent", "power socket",
    "light switch", "carpet", "smoke detector", "doormat", "ceiling fan", "cable", "handrail",
)

#: (stored instruction, new instruction, the same walk?)
PAIRS: tuple[tuple[str, str, bool], ...] = (
    ("Go to the blue trash can", "Head over to the blue bin", True),
    ("Find the red chair", "Look for the red chair", True),
    ("Walk to the door", "Go to the door", True),
    ("Turn left and go to the sofa", "Make a left turn and walk to the couch", True),
    ("Go through the door and stop at the plant",
     "Pass through the door, then stop at the potted plant", True),
    ("Move forward 2 metres", "Go straight ahead for two meters", True),
    ("Go to the whiteboard", "Walk over to the white board", True),
    ("Find the bookshelf", "Locate the bookcase", True),
    ("Go to the second door on the left", "Head to the 2nd door on your left", True),
    ("Walk to the window and wait", "Go to the window and wait there", True),
    ("Turn around and go to the cabinet", "Turn back and walk to the cupboard", True),
    ("Follow the person", "Follow that man", True),
    ("Go to the box next to the sofa", "Walk to the box beside the couch", True),
    ("Go to the table at the far end of the room", "Head to the farthest table in the room",
     True),
    ("Don't go to the stairs, go to the door", "Avoid the staircase and go to the door", True),
    ("Go to the plant", "Walk to the potted plant", True),
    ("Go to the trash can by the window", "Go to the bin near the window", True),
    ("Find the backpack", "Look for the rucksack", True),
    ("Go to the fire extinguisher", "Walk over to the fire extinguisher", True),
    ("Go to the printer", "Head over to the printer please", True),
    ("Stop at the refrigerator", "Go to the fridge and stop", True),
    ("Go to the end of the hallway", "Walk to the end of the corridor", True),
    ("Find the blue bin", "Find the red bin", False),
    ("Turn left", "Turn right", False),
    ("Go to the second door", "Go to the third door", False),
    ("Move forward 2 metres", "Move forward 3 metres", False),
    ("Go to the chair", "Go to the table", False),
    ("Go past the door", "Go to the door", False),
    ("Go to the sofa next to the window", "Go to the sofa opposite the window", False),
    ("Go to the nearest chair", "Go to the farthest chair", False),
    ("Go to the door, then the chair", "Go to the chair, then the door", False),
    ("Don't go to the stairs", "Go to the stairs", False),
    ("Turn left and go to the plant", "Turn right and go to the plant", False),
    ("Go to the fire extinguisher", "Go to the printer", False),
    ("Find the person", "Follow the person", False),
    ("Go to the first door on the left", "Go to the first door on the right", False),
    ("Walk to the green plant", "Walk to the yellow plant", False),
    ("Go to the box behind the sofa", "Go to the box in front of the sofa", False),
    ("Go forward two steps", "Go back two steps", False),
    ("Go to the cabinet", "Go to the whiteboard", False),
    ("Go to the microwave", "Go to the refrigerator", False),
    ("Go to the trash can by the window", "Go to the trash can by the door", False),
    ("Stop at the second table", "Stop at the last table", False),
    ("Move forward 2 metres", "Move forward 2 steps", False),
    ("Go to the big box", "Go to the small box", False),
    # written after the slots and thresholds were set, not tuned on
    ("Go to the whiteboard and then turn right", "Walk to the whiteboard, then turn right",
     True),
    ("Find a person and follow them", "Locate someone and follow them", True),
    ("Go to the sofa in the corner", "Head to the couch in the corner", True),
    ("Walk forward three metres and stop", "Go forward 3 m, then stop", True),
    ("Go to the plant behind the table", "Walk to the plant behind the desk", True),
    ("Go to the third window", "Head to the 3rd window", True),
    ("Go to the plant behind the table", "Go to the plant under the table", False),
    ("Walk forward three metres and stop", "Walk forward four metres and stop", False),
    ("Go to the sofa in the corner", "Go to the sofa in the hallway", False),
    ("Find a person and follow them", "Find a person and stop", False),
    ("Go to the white cabinet", "Go to the black cabinet", False),
    ("Turn right at the door", "Turn left at the door", False),
)
#: The lexical row's floor (spelling similarity of the two instructions).
LEXICAL_PARAPHRASE_SCORE = 0.6


def synonym_grounding(grounder: Grounder) -> str:
    right = wrong = abstained = skipped_lexicon = skipped_kind = 0
    misses: list[str] = []
    for phrase, kinds in SYNONYMS.items():
        if not any(k in ontology.KINDS for k in kinds):
            skipped_kind += 1
            continue
        if ontology.category_of(phrase) is not None:
            skipped_lexicon += 1
            continue
        found = ground_kind(phrase, grounder)
        if found is None:
            abstained += 1
            misses.append(f"{phrase}->?")
        elif any(ontology.answers_to(found.kind, k) for k in kinds):  # a tall plant is a plant
            right += 1
        else:
            wrong += 1
            misses.append(f"{phrase}->{found.kind}")
    false = [f"{p}->{k.kind}" for p in NO_KIND if (k := ground_kind(p, grounder)) is not None]
    grounded_none = len(false)
    total = right + wrong + abstained
    return (f"{grounder.name:28s} right {right}/{total} ({right / max(total, 1):.0%}), wrong "
            f"{wrong}, ungrounded {abstained}; no-kind phrases grounded {grounded_none}/"
            f"{len(NO_KIND)}  [left out: {skipped_lexicon} now in the lexicon, {skipped_kind} "
            f"kinds absent]\n      misses: {', '.join(misses) or '-'}\n      no-kind phrases "
            f"grounded: {', '.join(false) or '-'}")


def _scores(decisions: list[tuple[bool, bool]]) -> str:
    tp = sum(1 for same, reused in decisions if same and reused)
    fp = sum(1 for same, reused in decisions if not same and reused)
    fn = sum(1 for same, reused in decisions if same and not reused)
    precision = tp / (tp + fp) if tp + fp else 1.0
    recall = tp / (tp + fn) if tp + fn else 1.0
    return f"precision {precision:.2f} recall {recall:.2f} (reused {tp + fp}: {fp} wrongly)"


def paraphrase_reuse(grounder: Grounder | None) -> list[str]:
    lines = []
    exact = [(same, a.strip(" .").lower() == b.strip(" .").lower()) for a, b, same in PAIRS]
    lines.append(f"{'exact key (no embedder)':40s} {_scores(exact)}")
    lexical = lexical_grounder()
    spelt = [(same, choose_paraphrase(b, [a], lexical, LEXICAL_PARAPHRASE_SCORE, 0.0)
              is not None) for a, b, same in PAIRS]
    lines.append(f"{'spelling + slots':40s} {_scores(spelt)}")
    if grounder is None:
        return lines
    cosine = [(same, grounder.similarity(a, b) >= PARAPHRASE_MIN_SCORE) for a, b, same in PAIRS]
    alone = f"embedding alone (>= {PARAPHRASE_MIN_SCORE:.2f})"
    lines.append(f"{alone:40s} {_scores(cosine)}")
    wrong: list[str] = []
    shipped = []
    with tempfile.TemporaryDirectory() as folder:
        store = ExperienceStore(Path(folder) / "memory.sqlite", grounder=grounder)
        start = Pose(0.0, 0.0, 0.0)
        for index, (a, b, same) in enumerate(PAIRS):
            environment = f"scene-{index}"  # one stored instruction per pair
            store.store(a, environment, start, 0.5, [(0, 0), (0, 1)], 0.0)
            found = store.lookup(b, environment, start, 0.5)
            reused = found is not None
            shipped.append((same, reused))
            if reused != same:
                wrong.append(f"{b!r} {'reused' if reused else 'missed'}")
        store.close()
    lines.append(f"{'embedding + slots (the store)':40s} {_scores(shipped)}")
    lines.append(f"      errors: {', '.join(wrong) or '-'}")
    return lines


def embedder_cost() -> str:
    embedder = minilm.MiniLM()
    phrases = [p for p, _ in SYNONYMS.items()] + [b for _, b, _ in PAIRS]
    singles = []
    for phrase in phrases:
        t = time.perf_counter()
        embedder.embed([phrase])
        singles.append(time.perf_counter() - t)
    t = time.perf_counter()
    for i in range(0, len(phrases), 32):
        embedder.embed(phrases[i:i + 32])
    batched = (time.perf_counter() - t) / len(phrases)
    return (f"{embedder.name}: warm "
            f"{statistics.median(singles) * 1000:.1f} ms per phrase one at a time (median of "
            f"{len(phrases)}), {batched * 1000:.1f} ms per phrase in batches of 32, "
            f"{minilm.THREADS} onnxruntime thread")


def main() -> None:
    semantic = Grounder(minilm.MiniLM()) if minilm.available() else None
    load = None
    if semantic is not None:
        started = time.perf_counter()
        semantic.similarity("load", "the model")
        load = time.perf_counter() - started
    positives = sum(any(k in ontology.KINDS for k in kinds) for kinds in SYNONYMS.values())
    print(f"(a) synonym grounding: {len(SYNONYMS)} phrases ({positives} with a kind in this "
          f"ontology of {len(ontology.KINDS)}), {len(NO_KIND)} naming none")
    for grounder in (lexical_grounder(), semantic):
        if grounder is not None:
            print("   ", synonym_grounding(grounder))
    same = sum(s for *_, s in PAIRS)
    print(f"(b) paraphrase reuse: {len(PAIRS)} pairs, {same} paraphrases, "
          f"{len(PAIRS) - same} different walks")
    for line in paraphrase_reuse(semantic):
        print("   ", line)
    if semantic is None:
        print("(c) no embedder installed: pip install 'brainnav[embed]'")
    else:
        print(f"(c) load {load:.2f} s (first phrase, imports included);", embedder_cost())


if __name__ == "__main__":
    main()
