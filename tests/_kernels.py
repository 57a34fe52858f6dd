"""A notebook client whose kernel is this interpreter, whatever kernelspecs the machine has.

The kernelspec is ipykernel's own (``argv`` starts with ``sys.executable``), written into the
test's temporary folder and the only one the kernel manager searches, so a ``python3`` spec of
another Python (in ``~/.local/share/jupyter``, say) is never picked and nothing is installed.
"""

from __future__ import annotations

from pathlib import Path

KERNEL_NAME = "moro-test-python"


def notebook_client(notebook, folder: Path, timeout: int):
    """An nbclient ``NotebookClient`` running ``notebook`` with working directory ``folder``."""
    from ipykernel.kernelspec import write_kernel_spec
    from jupyter_client.kernelspec import KernelSpecManager
    from jupyter_client.manager import AsyncKernelManager
    from nbclient import NotebookClient
    from traitlets import default

    kernels = folder / ".kernels"
    write_kernel_spec(kernels / KERNEL_NAME)

    class FolderKernelManager(AsyncKernelManager):
        """Finds kernelspecs in ``kernels`` only; the client owns it and shuts its kernel down."""

        @default("kernel_spec_manager")
        def _kernel_spec_manager_default(self) -> KernelSpecManager:
            return KernelSpecManager(kernel_dirs=[str(kernels)], ensure_native_kernel=False)

    return NotebookClient(
        notebook,
        kernel_name=KERNEL_NAME,
        kernel_manager_class=FolderKernelManager,
        timeout=timeout,
        resources={"metadata": {"path": str(folder)}},
    )
