"""One-process, launch-free harness: any set of paper_ros nodes on one executor.

    with Harness() as h:
        script = h.add(ScriptNode, scenario="config/scenarios/two_corner_lift.yaml", lockstep=True)
        rec = h.add(RecorderNode, output="out/x.mcap", topics=[HANDLES])
        h.lockstep(script, [(rec, HANDLES)])

Each harness has its own rclpy context (so harnesses never share state) on
the process' ROS_DOMAIN_ID, over real DDS. Lockstep mode makes a run
deterministic: the producer publishes one message, then the harness spins
until every consumer has processed it, then the next.

Producers expose ``step() -> bool`` and ``published_count(topic)``;
consumers expose ``message_count(topic)``; both expose their publishers or
subscriptions through the usual rclpy node API.
"""
from __future__ import annotations

import time
from typing import Callable, Iterable, TypeVar

from paper_ros.ros.env import ensure_ros_environment

ensure_ros_environment()

import rclpy  # noqa: E402
from rclpy.context import Context  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402

N = TypeVar("N")


class HarnessTimeout(TimeoutError):
    """A wait in the harness ran out of time; the message says what was awaited."""


class Harness:
    def __init__(self, domain_id: int | None = None, args: list[str] | None = None):
        self.context = Context()
        kwargs = {"context": self.context, "args": args or []}
        if domain_id is not None:
            kwargs["domain_id"] = domain_id
        rclpy.init(**kwargs)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.nodes: list = []

    def add(self, cls: Callable[..., N], **params) -> N:
        """Build a node of ``cls`` with these parameters and spin it on the executor."""
        node = cls(context=self.context, **params)
        self.nodes.append(node)
        self.executor.add_node(node)
        return node

    def remove(self, node) -> None:
        """Finish and destroy one node (e.g. to close a recorder mid-run)."""
        self.executor.remove_node(node)
        node.finish()
        node.destroy_node()
        self.nodes.remove(node)

    def spin_once(self, timeout: float = 0.01) -> None:
        self.executor.spin_once(timeout_sec=timeout)

    def spin_for(self, seconds: float) -> None:
        """Spin for a wall-clock duration."""
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.spin_once(min(0.01, max(end - time.monotonic(), 0.0)))

    def spin_until(self, predicate: Callable[[], bool], timeout: float = 10.0, what: str = "condition") -> None:
        """Spin until ``predicate()`` holds; HarnessTimeout after ``timeout`` s."""
        end = time.monotonic() + timeout
        while not predicate():
            if time.monotonic() > end:
                raise HarnessTimeout(f"harness: timed out after {timeout:g} s waiting for {what}")
            self.spin_once(0.005)

    def lockstep(self, producer, consumers: Iterable[tuple], frames: int | None = None,
                 timeout: float = 30.0, on_frame: Callable[[int], None] | None = None) -> int:
        """Run ``producer.step()`` until it ends (or ``frames`` steps), each step
        followed by spinning until every consumer has processed everything
        published so far. Consumers are (node, topic) — fed by the producer —
        or (node, topic, source) for a chain (e.g. the recorder of /paper/mesh
        fed by the simulation, itself fed by the script). Returns the steps run."""
        chain = [(c[0], c[1], c[2] if len(c) > 2 else producer) for c in consumers]

        def matched() -> bool:
            for src in {id(s): s for _, _, s in chain}.values():
                for topic in {t for _, t, s in chain if s is src}:
                    need = sum(1 for _, t, s in chain if s is src and t == topic)
                    if not any(p.topic_name == topic and p.get_subscription_count() >= need for p in src.publishers):
                        return False
            return True

        self.spin_until(matched, timeout, f"consumers of {sorted({t for _, t, _ in chain})} to match")
        n = 0
        while frames is None or n < frames:
            if not producer.step():
                break
            n += 1
            self.spin_until(lambda: all(c.message_count(t) >= s.published_count(t) for c, t, s in chain),
                            timeout, f"consumers to process step {n}")
            if on_frame is not None:
                on_frame(n)
        return n

    def close(self) -> None:
        for node in list(self.nodes):
            self.remove(node)
        self.executor.shutdown()
        rclpy.try_shutdown(context=self.context)

    def __enter__(self) -> "Harness":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
