//! Vulkan instance, physical-device choice, logical device with one compute queue,
//! the gpu-allocator, and the validation layer (GLINT_VALIDATION=1).

use ash::vk;
use gpu_allocator::vulkan::{Allocator, AllocatorCreateDesc};
use std::ffi::{c_void, CStr, CString};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// Errors from the GPU layer, with what was being done.
#[derive(Debug)]
pub struct GpuError(pub String);

impl std::fmt::Display for GpuError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}
impl std::error::Error for GpuError {}

pub(crate) trait Context_<T> {
    fn ctx(self, what: &str) -> Result<T, GpuError>;
}
impl<T> Context_<T> for Result<T, vk::Result> {
    fn ctx(self, what: &str) -> Result<T, GpuError> {
        self.map_err(|e| GpuError(format!("{what}: {e}")))
    }
}

/// How to pick a device: by position in `glint info --devices`, by a substring of its
/// name, or automatically (discrete > integrated > virtual > CPU).
#[derive(Clone, Debug, Default)]
pub enum DeviceSelector {
    #[default]
    Auto,
    Index(usize),
    Name(String),
}

impl DeviceSelector {
    pub fn parse(s: &str) -> Self {
        match s.parse::<usize>() {
            Ok(i) => DeviceSelector::Index(i),
            Err(_) => DeviceSelector::Name(s.to_string()),
        }
    }
}

#[derive(Clone, Debug)]
pub struct DeviceInfo {
    pub index: usize,
    pub name: String,
    pub kind: String,
    pub api_version: String,
    /// `VkPhysicalDeviceIDProperties::deviceUUID` as 8-4-4-4-12 hex digits; on NVIDIA the
    /// same UUID as `nvidia-smi -L` and CUDA show (there prefixed `GPU-`).
    pub uuid: String,
    pub heap_bytes: u64,
    pub max_storage_buffer_range: u64,
    pub timestamp_period_ns: f32,
}

/// Validation messages (errors and warnings) counted by the debug messenger; any fails a test.
static VALIDATION_ERRORS: AtomicU64 = AtomicU64::new(0);
static VALIDATION_LOG: Mutex<Vec<String>> = Mutex::new(Vec::new());

/// With GLINT_VALIDATION_LOG=FILE, every validation message (errors and warnings, of this
/// process and of child processes that inherit the variable) is appended to FILE as one line,
/// so a whole test suite's messages can be counted.
fn log_validation_message(severity: vk::DebugUtilsMessageSeverityFlagsEXT, msg: &str) {
    static LOG: std::sync::OnceLock<Option<std::path::PathBuf>> = std::sync::OnceLock::new();
    let Some(path) = LOG.get_or_init(|| std::env::var_os("GLINT_VALIDATION_LOG").map(Into::into)) else {
        return;
    };
    use std::io::Write;
    if let Ok(mut f) = std::fs::OpenOptions::new().create(true).append(true).open(path) {
        let _ = writeln!(f, "{severity:?}: {}", msg.replace('\n', " "));
    }
}

unsafe extern "system" fn debug_callback(
    severity: vk::DebugUtilsMessageSeverityFlagsEXT,
    _ty: vk::DebugUtilsMessageTypeFlagsEXT,
    data: *const vk::DebugUtilsMessengerCallbackDataEXT<'_>,
    _user: *mut c_void,
) -> vk::Bool32 {
    let msg = if data.is_null() || (*data).p_message.is_null() {
        String::from("(no message)")
    } else {
        CStr::from_ptr((*data).p_message).to_string_lossy().into_owned()
    };
    log_validation_message(severity, &msg);
    // Errors and warnings both count: the tests fail on any message.
    let kind = if severity.contains(vk::DebugUtilsMessageSeverityFlagsEXT::ERROR) {
        "error"
    } else if severity.contains(vk::DebugUtilsMessageSeverityFlagsEXT::WARNING) {
        "warning"
    } else {
        return vk::FALSE;
    };
    VALIDATION_ERRORS.fetch_add(1, Ordering::SeqCst);
    eprintln!("[vulkan validation {kind}] {msg}");
    if let Ok(mut log) = VALIDATION_LOG.lock() {
        log.push(format!("{kind}: {msg}"));
    }
    vk::FALSE
}

/// One Vulkan device with a compute queue; shared by everything that renders, also across
/// threads: the queue is locked around submits, each command buffer has its own pool, and
/// the allocator and the kernel store are behind mutexes.
pub struct Context {
    pub entry: ash::Entry,
    pub instance: ash::Instance,
    pub physical_device: vk::PhysicalDevice,
    pub device: ash::Device,
    pub queue: vk::Queue,
    pub queue_family: u32,
    pub allocator: Arc<Mutex<Option<Allocator>>>,
    /// Held around every use of `queue` (vkQueueSubmit and vkDeviceWaitIdle need the queue
    /// externally synchronized), so that threads may share one context.
    queue_lock: Mutex<()>,
    pub info: DeviceInfo,
    pub validation: bool,
    /// Layouts and compute pipelines shared by every `KernelSet` of this context, so that a
    /// kernel is compiled once per process, not once per render (lavapipe's disk cache still
    /// leaves seconds of LLVM code generation per pipeline).
    pub(crate) kernels: Arc<Mutex<super::pipeline::KernelStore>>,
    debug: Option<(ash::ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT)>,
    /// The watchdog: the longest wait for one submission, in milliseconds.
    watchdog_ms: AtomicU64,
    /// Set when a submission outlived the watchdog or the device was lost. The GPU may still
    /// run the stuck work, so from then on nothing of this context is destroyed (the process
    /// is expected to write what it has and exit); see `Context::is_hung`.
    pub(crate) hung: Arc<AtomicBool>,
}

/// How long one submission may run before the watchdog gives up on it (`--watchdog`).
pub const DEFAULT_WATCHDOG: Duration = Duration::from_secs(300);

fn kind_name(t: vk::PhysicalDeviceType) -> &'static str {
    match t {
        vk::PhysicalDeviceType::DISCRETE_GPU => "discrete GPU",
        vk::PhysicalDeviceType::INTEGRATED_GPU => "integrated GPU",
        vk::PhysicalDeviceType::VIRTUAL_GPU => "virtual GPU",
        vk::PhysicalDeviceType::CPU => "CPU",
        _ => "other",
    }
}

fn kind_rank(t: vk::PhysicalDeviceType) -> u32 {
    match t {
        vk::PhysicalDeviceType::DISCRETE_GPU => 0,
        vk::PhysicalDeviceType::INTEGRATED_GPU => 1,
        vk::PhysicalDeviceType::VIRTUAL_GPU => 2,
        vk::PhysicalDeviceType::CPU => 3,
        _ => 4,
    }
}

/// Whether the validation layer is requested by the environment (GLINT_VALIDATION=1).
pub fn validation_requested() -> bool {
    std::env::var("GLINT_VALIDATION")
        .map(|v| v != "0" && !v.is_empty())
        .unwrap_or(false)
}

fn load_entry() -> Result<ash::Entry, GpuError> {
    unsafe { ash::Entry::load() }.map_err(|e| {
        GpuError(format!(
            "cannot load the Vulkan loader (libvulkan.so.1): {e}; install libvulkan1 and mesa-vulkan-drivers"
        ))
    })
}

fn create_instance(entry: &ash::Entry, validation: bool) -> Result<ash::Instance, GpuError> {
    let app_name = CString::new("glint").unwrap();
    let app = vk::ApplicationInfo::default()
        .application_name(&app_name)
        .api_version(vk::API_VERSION_1_2);
    let layer = CString::new("VK_LAYER_KHRONOS_validation").unwrap();
    let layers: Vec<*const i8> = if validation { vec![layer.as_ptr()] } else { vec![] };
    let exts: Vec<*const i8> = if validation {
        vec![ash::ext::debug_utils::NAME.as_ptr()]
    } else {
        vec![]
    };
    if validation {
        let available = unsafe { entry.enumerate_instance_layer_properties() }.ctx("enumerate layers")?;
        let found = available
            .iter()
            .any(|l| l.layer_name_as_c_str().map(|n| n == layer.as_c_str()).unwrap_or(false));
        if !found {
            return Err(GpuError(
                "GLINT_VALIDATION is set but VK_LAYER_KHRONOS_validation is not installed (Debian: vulkan-validationlayers)".into(),
            ));
        }
    }
    let info = vk::InstanceCreateInfo::default()
        .application_info(&app)
        .enabled_layer_names(&layers)
        .enabled_extension_names(&exts);
    unsafe { entry.create_instance(&info, None) }.ctx("vkCreateInstance")
}

fn describe(instance: &ash::Instance, index: usize, pd: vk::PhysicalDevice) -> DeviceInfo {
    let props = unsafe { instance.get_physical_device_properties(pd) };
    let mem = unsafe { instance.get_physical_device_memory_properties(pd) };
    let heap_bytes = mem.memory_heaps[..mem.memory_heap_count as usize]
        .iter()
        .filter(|h| h.flags.contains(vk::MemoryHeapFlags::DEVICE_LOCAL))
        .map(|h| h.size)
        .max()
        .unwrap_or(0);
    let v = props.api_version;
    let mut id = vk::PhysicalDeviceIDProperties::default();
    let mut props2 = vk::PhysicalDeviceProperties2::default().push_next(&mut id);
    unsafe { instance.get_physical_device_properties2(pd, &mut props2) };
    let u = id.device_uuid;
    let hex = |r: std::ops::Range<usize>| u[r].iter().map(|b| format!("{b:02x}")).collect::<String>();
    let uuid = format!(
        "{}-{}-{}-{}-{}",
        hex(0..4),
        hex(4..6),
        hex(6..8),
        hex(8..10),
        hex(10..16)
    );
    DeviceInfo {
        index,
        name: props
            .device_name_as_c_str()
            .map(|c| c.to_string_lossy().into_owned())
            .unwrap_or_default(),
        kind: kind_name(props.device_type).to_string(),
        api_version: format!(
            "{}.{}.{}",
            vk::api_version_major(v),
            vk::api_version_minor(v),
            vk::api_version_patch(v)
        ),
        uuid,
        heap_bytes,
        max_storage_buffer_range: props.limits.max_storage_buffer_range as u64,
        timestamp_period_ns: props.limits.timestamp_period,
    }
}

/// Lists the Vulkan devices in the order `--device INDEX` uses.
pub fn list_devices() -> Result<Vec<DeviceInfo>, GpuError> {
    let entry = load_entry()?;
    let instance = create_instance(&entry, false)?;
    let pds = unsafe { instance.enumerate_physical_devices() }.ctx("enumerate devices")?;
    let out = pds
        .iter()
        .enumerate()
        .map(|(i, &pd)| describe(&instance, i, pd))
        .collect();
    unsafe { instance.destroy_instance(None) };
    Ok(out)
}

impl Context {
    /// Creates a context on the selected device; validation per GLINT_VALIDATION.
    pub fn new(selector: &DeviceSelector) -> Result<Self, GpuError> {
        Self::with_validation(selector, validation_requested())
    }

    pub fn with_validation(selector: &DeviceSelector, validation: bool) -> Result<Self, GpuError> {
        let entry = load_entry()?;
        let instance = create_instance(&entry, validation)?;
        let debug = if validation {
            let du = ash::ext::debug_utils::Instance::new(&entry, &instance);
            let info = vk::DebugUtilsMessengerCreateInfoEXT::default()
                .message_severity(
                    vk::DebugUtilsMessageSeverityFlagsEXT::ERROR | vk::DebugUtilsMessageSeverityFlagsEXT::WARNING,
                )
                .message_type(
                    vk::DebugUtilsMessageTypeFlagsEXT::GENERAL
                        | vk::DebugUtilsMessageTypeFlagsEXT::VALIDATION
                        | vk::DebugUtilsMessageTypeFlagsEXT::PERFORMANCE,
                )
                .pfn_user_callback(Some(debug_callback));
            let m = unsafe { du.create_debug_utils_messenger(&info, None) }.ctx("create debug messenger")?;
            Some((du, m))
        } else {
            None
        };
        let pds = unsafe { instance.enumerate_physical_devices() }.ctx("enumerate devices")?;
        if pds.is_empty() {
            return Err(GpuError(
                "no Vulkan device found; install mesa-vulkan-drivers for the lavapipe CPU device".into(),
            ));
        }
        let infos: Vec<DeviceInfo> = pds
            .iter()
            .enumerate()
            .map(|(i, &pd)| describe(&instance, i, pd))
            .collect();
        let chosen = match selector {
            DeviceSelector::Auto => {
                let mut best = 0;
                for (i, &pd) in pds.iter().enumerate() {
                    let t = unsafe { instance.get_physical_device_properties(pd) }.device_type;
                    let tb = unsafe { instance.get_physical_device_properties(pds[best]) }.device_type;
                    if kind_rank(t) < kind_rank(tb) {
                        best = i;
                    }
                }
                best
            }
            DeviceSelector::Index(i) => {
                if *i >= pds.len() {
                    return Err(GpuError(format!(
                        "--device {i}: only {} device(s) present (see `glint info --devices`)",
                        pds.len()
                    )));
                }
                *i
            }
            DeviceSelector::Name(n) => {
                let lower = n.to_lowercase();
                // A UUID (as `glint info --devices` prints it, or nvidia-smi's `GPU-…`) or a name part.
                let uuid = lower.strip_prefix("gpu-").unwrap_or(&lower);
                infos
                    .iter()
                    .position(|d| d.uuid == uuid)
                    .or_else(|| infos.iter().position(|d| d.name.to_lowercase().contains(&lower)))
                    .ok_or_else(|| {
                        GpuError(format!(
                            "--device {n:?}: no device has this UUID or a name that contains it; devices: {}",
                            infos
                                .iter()
                                .map(|d| format!("{} ({})", d.name, d.uuid))
                                .collect::<Vec<_>>()
                                .join(", ")
                        ))
                    })?
            }
        };
        let physical_device = pds[chosen];
        let info = infos[chosen].clone();

        let families = unsafe { instance.get_physical_device_queue_family_properties(physical_device) };
        let queue_family = families
            .iter()
            .position(|f| f.queue_flags.contains(vk::QueueFlags::COMPUTE))
            .ok_or_else(|| GpuError(format!("{}: no compute queue", info.name)))? as u32;
        let priorities = [1.0f32];
        let queue_info = [vk::DeviceQueueCreateInfo::default()
            .queue_family_index(queue_family)
            .queue_priorities(&priorities)];
        let features = vk::PhysicalDeviceFeatures::default().shader_int64(false);
        let mut f12 = vk::PhysicalDeviceVulkan12Features::default();
        let device_info = vk::DeviceCreateInfo::default()
            .queue_create_infos(&queue_info)
            .enabled_features(&features)
            .push_next(&mut f12);
        let device = unsafe { instance.create_device(physical_device, &device_info, None) }.ctx("vkCreateDevice")?;
        let queue = unsafe { device.get_device_queue(queue_family, 0) };
        let allocator = Allocator::new(&AllocatorCreateDesc {
            instance: instance.clone(),
            device: device.clone(),
            physical_device,
            debug_settings: Default::default(),
            buffer_device_address: false,
            allocation_sizes: Default::default(),
        })
        .map_err(|e| GpuError(format!("gpu-allocator: {e}")))?;
        let kernels = Arc::new(Mutex::new(super::pipeline::KernelStore::new(&device)?));
        Ok(Context {
            entry,
            instance,
            physical_device,
            device,
            queue,
            queue_family,
            allocator: Arc::new(Mutex::new(Some(allocator))),
            queue_lock: Mutex::new(()),
            info,
            validation,
            kernels,
            debug,
            watchdog_ms: AtomicU64::new(DEFAULT_WATCHDOG.as_millis() as u64),
            hung: Arc::new(AtomicBool::new(false)),
        })
    }

    /// Sets the watchdog: a submission that has not finished after `limit` fails with an error
    /// instead of waiting forever (at least 1 ms).
    pub fn set_watchdog(&self, limit: Duration) {
        self.watchdog_ms
            .store((limit.as_millis() as u64).max(1), Ordering::SeqCst);
    }

    pub fn watchdog(&self) -> Duration {
        Duration::from_millis(self.watchdog_ms.load(Ordering::SeqCst))
    }

    /// True once a submission outlived the watchdog or the device was lost: the GPU may be
    /// running the stuck work still, so buffers, pools and the device are leaked, not
    /// destroyed, and no further work can be submitted.
    pub fn is_hung(&self) -> bool {
        self.hung.load(Ordering::SeqCst)
    }

    /// Number of validation messages (errors and warnings) reported so far in this process.
    pub fn validation_errors() -> u64 {
        VALIDATION_ERRORS.load(Ordering::SeqCst)
    }

    /// The validation messages reported so far in this process.
    pub fn validation_messages() -> Vec<String> {
        VALIDATION_LOG.lock().map(|l| l.clone()).unwrap_or_default()
    }

    /// A primary command buffer in a pool of its own (a pool must not be used by two threads
    /// at once); both are freed when the `Commands` is dropped.
    pub fn command_buffer(&self) -> Result<Commands<'_>, GpuError> {
        let pool_info = vk::CommandPoolCreateInfo::default()
            .queue_family_index(self.queue_family)
            .flags(vk::CommandPoolCreateFlags::RESET_COMMAND_BUFFER);
        let pool = unsafe { self.device.create_command_pool(&pool_info, None) }.ctx("create command pool")?;
        let info = vk::CommandBufferAllocateInfo::default()
            .command_pool(pool)
            .level(vk::CommandBufferLevel::PRIMARY)
            .command_buffer_count(1);
        match unsafe { self.device.allocate_command_buffers(&info) }.ctx("allocate command buffer") {
            Ok(cbs) => Ok(Commands {
                device: &self.device,
                hung: &self.hung,
                pool,
                cb: cbs[0],
            }),
            Err(e) => {
                unsafe { self.device.destroy_command_pool(pool, None) };
                Err(e)
            }
        }
    }

    /// Records commands with `f` into a fresh command buffer, submits, and waits.
    pub fn run<F: FnOnce(vk::CommandBuffer)>(&self, f: F) -> Result<(), GpuError> {
        let commands = self.command_buffer()?;
        let cb = commands.cb;
        let begin = vk::CommandBufferBeginInfo::default().flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
        unsafe { self.device.begin_command_buffer(cb, &begin) }.ctx("begin command buffer")?;
        f(cb);
        unsafe { self.device.end_command_buffer(cb) }.ctx("end command buffer")?;
        self.submit_and_wait(cb)
    }

    /// Submits one recorded command buffer and waits on a fence.
    /// Submits one recorded command buffer and waits on a fence, at most the watchdog's time.
    /// A wait past it, or a lost device, marks the context hung (`is_hung`) and is an error
    /// that says so.
    pub fn submit_and_wait(&self, cb: vk::CommandBuffer) -> Result<(), GpuError> {
        if self.is_hung() {
            return Err(GpuError(
                "the GPU is hung or lost: no further work can be submitted".into(),
            ));
        }
        let fence = unsafe { self.device.create_fence(&vk::FenceCreateInfo::default(), None) }.ctx("create fence")?;
        let cbs = [cb];
        let submit = [vk::SubmitInfo::default().command_buffers(&cbs)];
        let limit = self.watchdog();
        let submitted = {
            let _queue = self.queue_lock.lock().unwrap_or_else(|e| e.into_inner());
            unsafe { self.device.queue_submit(self.queue, &submit, fence) }
        };
        let waited = submitted.and_then(|_| unsafe {
            self.device
                .wait_for_fences(&[fence], true, limit.as_nanos().min(u64::MAX as u128) as u64)
        });
        match waited {
            Ok(()) => {
                unsafe { self.device.destroy_fence(fence, None) };
                Ok(())
            }
            Err(vk::Result::TIMEOUT) => {
                self.hung.store(true, Ordering::SeqCst);
                Err(GpuError(format!(
                    "watchdog: the GPU made no progress on one submission for {:.0} s (a kernel stuck in a \
                     loop, or a hung device) on {}; glint stopped waiting (--watchdog sets the limit)",
                    limit.as_secs_f64(),
                    self.info.name
                )))
            }
            Err(vk::Result::ERROR_DEVICE_LOST) => {
                self.hung.store(true, Ordering::SeqCst);
                Err(GpuError(format!(
                    "the Vulkan device {} was lost (VK_ERROR_DEVICE_LOST: a driver reset, a GPU fault or \
                     a kernel killed by the driver's own timeout)",
                    self.info.name
                )))
            }
            Err(e) => {
                unsafe { self.device.destroy_fence(fence, None) };
                Err(GpuError(format!("submit and wait: {e}")))
            }
        }
    }

    /// A full compute/transfer/indirect memory barrier between dependent commands.
    pub fn barrier(&self, cb: vk::CommandBuffer) {
        let mb = [vk::MemoryBarrier::default()
            .src_access_mask(vk::AccessFlags::SHADER_WRITE | vk::AccessFlags::TRANSFER_WRITE)
            .dst_access_mask(
                vk::AccessFlags::SHADER_READ
                    | vk::AccessFlags::SHADER_WRITE
                    | vk::AccessFlags::INDIRECT_COMMAND_READ
                    | vk::AccessFlags::TRANSFER_READ
                    | vk::AccessFlags::TRANSFER_WRITE,
            )];
        unsafe {
            self.device.cmd_pipeline_barrier(
                cb,
                vk::PipelineStageFlags::COMPUTE_SHADER | vk::PipelineStageFlags::TRANSFER,
                vk::PipelineStageFlags::COMPUTE_SHADER
                    | vk::PipelineStageFlags::DRAW_INDIRECT
                    | vk::PipelineStageFlags::TRANSFER,
                vk::DependencyFlags::empty(),
                &mb,
                &[],
                &[],
            )
        };
    }

    pub fn wait_idle(&self) {
        if self.is_hung() {
            return;
        }
        let _queue = self.queue_lock.lock().unwrap_or_else(|e| e.into_inner());
        unsafe {
            let _ = self.device.device_wait_idle();
        }
    }
}

impl Drop for Context {
    fn drop(&mut self) {
        if self.is_hung() {
            // Leak the allocator too: dropping it would free memory the GPU may still use.
            if let Ok(mut a) = self.allocator.lock() {
                std::mem::forget(a.take());
            }
            return;
        }
        unsafe {
            let _ = self.device.device_wait_idle();
            if let Ok(mut k) = self.kernels.lock() {
                k.destroy(&self.device);
            }
            if let Ok(mut a) = self.allocator.lock() {
                a.take();
            }
            self.device.destroy_device(None);
            if let Some((du, m)) = self.debug.take() {
                du.destroy_debug_utils_messenger(m, None);
            }
            self.instance.destroy_instance(None);
        }
    }
}

/// A command buffer and the pool it was allocated from (`Context::command_buffer`).
pub struct Commands<'a> {
    device: &'a ash::Device,
    hung: &'a AtomicBool,
    pool: vk::CommandPool,
    pub cb: vk::CommandBuffer,
}

impl Drop for Commands<'_> {
    fn drop(&mut self) {
        // A hung submission may still use the command buffer.
        if self.hung.load(Ordering::SeqCst) {
            return;
        }
        unsafe { self.device.destroy_command_pool(self.pool, None) };
    }
}

/// A context is shared by threads (the tests share one per process).
const _: () = {
    const fn shareable<T: Send + Sync>() {}
    shareable::<Context>();
};
