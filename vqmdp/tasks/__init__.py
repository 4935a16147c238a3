"""Task models: the thesis's tasks (one module each) and ``Task``, the interface a user's own
task fills in (``vqmdp.tasks.task``; Gymnasium environments: ``vqmdp.tasks.gym``)."""
from .task import MapPolicy, Task, TaskError, build_mdp

__all__ = ["MapPolicy", "Task", "TaskError", "build_mdp"]
